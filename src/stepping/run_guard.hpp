// What stops a run early and keeps its results: the state guard (after every step, a non-finite
// or non-positive rho, h, u or m, or a non-finite state slot, in any particle ends the run with a
// message naming the particle id, the quantity, the step and the time, and the state goes to a
// crash file), SIGTERM/SIGINT (the run ends after the current step with a restart snapshot) and
// -max_walltime. The same particle check validates the rows of a restart file.
#pragma once
#include <petscsys.h>

#include <csignal>
#include <cstdint>
#include <string>

#include "core/model.hpp"
#include "sph/local.hpp"

namespace spmhd {

inline constexpr PetscInt64 kNoParticle = INT64_MAX;

// The first failing value of one particle (lowest global id over all ranks).
struct BadParticle {
  PetscInt64 gid = kNoParticle;  // kNoParticle: none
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

class RunGuard {
 public:
  explicit RunGuard(Model &m) : m_(m) {}
  RunGuard(const RunGuard &) = delete;
  RunGuard &operator=(const RunGuard &) = delete;
  ~RunGuard();  // the signal handlers the run replaced come back

  // SIGTERM and SIGINT set a flag for the rest of the run (a second one ends the process at once).
  PetscErrorCode Install();
  // After a step: one pass over the owned particles (rho of the step's last density pass lp where
  // it covers them) and one allreduce that also carries a caught signal and the -max_walltime
  // limit. *bad: the state failed (Bad() says where); *stop: end after this step.
  PetscErrorCode Check(const LocalParticles &lp, PetscBool *bad, PetscBool *stop);
  const BadParticle &Bad() const { return bad_; }
  int Signal() const { return signal_; }         // the signal that asked to stop (0: none)
  bool WallTimeReached() const { return wall_; }

 private:
  Model &m_;
  BadParticle bad_;
  int signal_ = 0;
  bool wall_ = false;
  bool installed_ = false;
  struct sigaction old_term_{}, old_int_{};
};

}  // namespace spmhd
