// State-guard test driver: runs a case through the public API with external rates that put a NaN
// into du/dt of one particle (the middle one of rank 0, away from fixed boundary particles) at t >= -nan_time, so that the state guard
// must stop the run. Prints the error's one-line message and exits 1 when the run fails, 0 otherwise.
#include <cmath>
#include <cstdio>
#include <limits>

#include "spmhd/spmhd.hpp"

namespace {
struct Inject {
  PetscReal t_nan = 0;
  PetscMPIInt rank = 0;
};

PetscErrorCode NanRate(void *ctx, PetscReal t, PetscInt n, const SpmhdStateLayout *lay, const PetscReal *, const PetscReal *, PetscReal *rates) {
  const auto *in = (const Inject *)ctx;
  if (in->rank == 0 && n > 0 && t >= in->t_nan && lay->iu >= 0) rates[(n / 2) * lay->nvar + lay->iu] = std::numeric_limits<PetscReal>::quiet_NaN();
  return 0;
}

PetscErrorCode OneLine(MPI_Comm, int, const char *, const char *, PetscErrorCode n, PetscErrorType p, const char *mess, void *) {
  if (p == PETSC_ERROR_INITIAL) std::fprintf(stderr, "state_guard: error: %s\n", mess ? mess : "");
  return n;
}
}  // namespace

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  Inject in;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &in.rank));
  PetscCall(PetscOptionsGetReal(nullptr, nullptr, "-nan_time", &in.t_nan, nullptr));
  Spmhd s;
  PetscCall(SpmhdCreate(PETSC_COMM_WORLD, &s));
  PetscCall(PetscPushErrorHandler(OneLine, nullptr));
  PetscErrorCode ierr = SpmhdSetFromOptions(s);
  if (!ierr) ierr = SpmhdSetExternalRates(s, NanRate, &in);
  if (!ierr) ierr = SpmhdSetUp(s);
  if (!ierr) ierr = SpmhdRun(s);
  PetscCall(PetscPopErrorHandler());
  PetscCall(SpmhdDestroy(&s));
  PetscCall(PetscFinalize());
  return ierr ? 1 : 0;
}
