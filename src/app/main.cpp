// spmhd driver: mpiexec -n N spmhd -options_file options/CASE.opts [options]; -help lists all.
#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

// -malloc_mmap_threshold MiB: libsuperlu_dist (which Debian's PETSc links) turns glibc's mmap
// allocation and heap trimming off as it loads (mallopt(M_MMAP_MAX, 0), mallopt(M_TRIM_THRESHOLD,
// -1)): every array then lives in the brk heap, nothing freed goes back, and the peak resident set
// is the heap's high-water mark with its holes. The driver gives blocks of this size and more their
// own mmap again (returned when freed) and trims the heap's top past twice that: the 3D Orszag-Tang
// slab at N = 1e6 peaks at 0.95 KiB per particle instead of 1.17 (bench/memory.sh). 0 leaves the
// allocator as the libraries set it (a step at N = 4.5e6 costs 10-15% less there, bench/README.md).
// Only the driver does this: a code that embeds the library keeps its own allocator settings.
PetscErrorCode MallocFromOptions() {
  PetscFunctionBegin;
  PetscInt mib = 32;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Memory allocation of the spmhd driver", "");
  PetscCall(PetscOptionsInt("-malloc_mmap_threshold",
                            "Blocks of this many MiB and more get their own mmap, returned when freed (0: as libsuperlu_dist leaves glibc, no mmap)", "",
                            mib, &mib, nullptr));
  PetscOptionsEnd();
  PetscCheck(mib >= 0 && mib <= 1024, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-malloc_mmap_threshold must be in [0, 1024] MiB (got %" PetscInt_FMT ")",
             mib);
#if defined(__GLIBC__)
  if (mib > 0 && sizeof(void *) == 8) {
    mallopt(M_MMAP_MAX, 65536);
    mallopt(M_MMAP_THRESHOLD, (int)(mib << 20));
    mallopt(M_TRIM_THRESHOLD, (int)std::min<PetscInt>(2 * mib, 1024) << 20);
  }
#endif
  PetscFunctionReturn(0);
}

// RunMain's error, and the signal that ended the run early (exit status 128 + signal, as a shell reports one).
PetscErrorCode RunMain(int *stop_signal) {
  PetscFunctionBegin;
  PetscBool help = PETSC_FALSE;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  PetscCall(MallocFromOptions());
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
