// Initial conditions, registered by name in a PetscFunctionList and chosen with -setup NAME.
// Each setup is called twice: Phase::Defaults (read its own options, give defaults for gamma,
// t_final and the domain) and Phase::Build (make this rank's share of the particles).
#pragma once
#include <petscsys.h>

#include <vector>

#include "core/sim.hpp"

namespace spmhd {

struct SetupContext {
  enum class Phase { Defaults, Build } phase = Phase::Defaults;
  MPI_Comm comm = MPI_COMM_WORLD;
  const char *prefix = nullptr;
  Params *par = nullptr;          // dim, kernel, hfact as chosen (Build); dim default may be set (Defaults)
  InitialConditions *ic = nullptr;
  PetscBool dim_set = PETSC_FALSE; // the user gave -dim
};
using SetupFn = PetscErrorCode (*)(SetupContext *);

PetscErrorCode SetupRegisterAll();
PetscErrorCode SetupFind(const char *name, SetupFn *fn);
PetscFunctionList SetupList();
// Every registered setup (for -help, which lists each setup's options).
const std::vector<SetupFn> &SetupAll();
PetscErrorCode SetupFinalize();

// Helpers shared by the setups.
// Cubic (or, with close_packed, hexagonal/fcc-like staggered) lattice of n[d] points filling
// [lo, hi) along the first dim axes; calls add(x) for each point owned by this rank's slice.
PetscErrorCode LatticePoints(MPI_Comm comm, int dim, const PetscInt n[3], const PetscReal lo[3], const PetscReal hi[3],
                             PetscBool close_packed, std::vector<PetscReal> *x);
// Splits a global list of N items evenly: this rank's [begin, end).
void EvenSplit(MPI_Comm comm, PetscInt64 N, PetscInt64 *begin, PetscInt64 *end);

}  // namespace spmhd
