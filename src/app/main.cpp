// spmhd driver: mpiexec -n N spmhd -options_file options/CASE.opts [options]; -help lists all.
#include <petscsys.h>

#include <cstdio>
#include <cstring>

#include "spmhd/spmhd.hpp"

static const char help[] = "spmhd: smoothed particle (magneto)hydrodynamics on PETSc DMSwarm + TS.\n"
                           "Usage: mpiexec -n N spmhd -options_file options/CASE.opts [-option value ...]\n\n";

namespace {
// Prints the first error message once, on one line, and lets the error propagate.
PetscErrorCode OneLineError(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n, PetscErrorType p,
                            const char *mess, void *ctx) {
  if (p == PETSC_ERROR_INITIAL) {
    std::fprintf(stderr, "spmhd: error: %s\n", mess && mess[0] ? mess : "(no message)");
    std::fflush(stderr);
  }
  return n;
}

// RunMain's error, and the signal that ended the run early (exit status 128 + signal, as a shell reports one).
PetscErrorCode RunMain(int *stop_signal) {
  PetscFunctionBegin;
  PetscBool help = PETSC_FALSE;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  Spmhd s;
  PetscCall(SpmhdCreate(PETSC_COMM_WORLD, &s));
  PetscErrorCode ierr = SpmhdSetFromOptions(s);
  if (!ierr && !help) ierr = SpmhdSetUp(s);
  if (!ierr) ierr = SpmhdCheckUnusedOptions(s);  // with -help it only lists -options_allow_unused
  if (!ierr && !help) ierr = SpmhdRun(s);
  PetscCall(SpmhdGetStopSignal(s, stop_signal));
  if (!ierr && !help) {
    TS ts;
    PetscInt steps;
    PetscInt64 nrhs;
    PetscReal t;
    PetscCall(SpmhdGetTS(s, &ts));
    PetscCall(TSViewFromOptions(ts, nullptr, "-ts_view"));
    PetscCall(SpmhdGetStepInfo(s, &steps, &nrhs, &t));
    PetscCall(PetscPrintf(PETSC_COMM_WORLD, "spmhd: done, %" PetscInt_FMT " steps, %" PetscInt64_FMT " RHS evaluations, t = %g\n", steps,
                          nrhs, (double)t));
  }
  PetscCall(SpmhdDestroy(&s));
  PetscFunctionReturn(ierr);
}
}  // namespace

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  PetscCall(PetscPushErrorHandler(OneLineError, nullptr));
  int stop_signal = 0;
  PetscErrorCode ierr = RunMain(&stop_signal);
  if (ierr == PETSC_ERR_SIG && stop_signal) {  // every rank stopped together, restart snapshot written
    PetscPopErrorHandler();
    PetscFinalize();
    return 128 + stop_signal;
  }
  if (ierr) {
    PetscMPIInt size;
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    if (size > 1) MPI_Abort(PETSC_COMM_WORLD, 1);
    PetscPopErrorHandler();
    PetscFinalize();
    return 1;
  }
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscFinalize());
  return 0;
}
