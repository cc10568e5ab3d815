// The test a particle's state must pass to go on: every state slot finite, u (adiabatic EOS),
// h, m and rho positive. The state guard applies it after every step, the restart reader to
// every row of a restart file, the RHS to the states it is asked to evaluate.
#pragma once
#include <petscsys.h>

#include <cstdint>
#include <string>

#include "core/context.hpp"

namespace spmhd {

inline constexpr PetscInt64 kNoParticle = INT64_MAX;

// The first failing value of one particle (lowest global id over all ranks).
struct BadParticle {
  PetscInt64 gid = kNoParticle;      // kNoParticle: none
  PetscInt64 row = -1;               // row in the file (restart validation) or local index
  char what[48] = "";                // quantity, with its component: "x[1]", "u", "rho", ...
  PetscReal value = 0;
  bool Found() const { return gid != kNoParticle; }
  std::string Describe() const;      // "particle id 12: u = nan (not finite)"
};

// This rank's first failing particle among n: every state slot finite, u (adiabatic) > 0, h = aux
// slot aH > 0, m > 0 and, where rho is given (rho[p * rho_stride]), rho > 0 (all finite).
// row0: row of the first one.
void FindBadParticle(const StateLayout &lay, PetscInt n, const PetscReal *state, const PetscReal *aux, const PetscReal *mass,
                     const PetscReal *rho, PetscInt rho_stride, const PetscInt64 *gid, PetscInt64 row0, BadParticle *bad);
// Collective: the details of the failing particle with the lowest id (given every rank's own, and
// the global lowest id) on every rank.
PetscErrorCode ShareBadParticle(MPI_Comm comm, PetscInt64 gid_min, BadParticle *bad);

}  // namespace spmhd
