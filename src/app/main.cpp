// spmhd driver: mpiexec -n N spmhd -options_file options/CASE.opts [options]; -help lists all.
#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <unistd.h>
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

// Transparent huge pages for the heap: glibc (2.35 and later) advises THP on the memory malloc
// takes from the kernel when the tunable glibc.malloc.hugetlb=1 is set, which it reads only as the
// process starts, so the driver sets it and executes itself again before MPI starts. On this
// project's 2-core VM a first touch of a 4 KiB page costs about 9 us; the individual-step Sedov
// run at 1.1e5 particles takes 29 000 of them per rank, 3 000 with the tunable, and 2.51 s instead
// of 2.69-2.79 s (bench/README.md, session 20); the second start costs about 60 ms (the shared
// libraries load again). A GLIBC_TUNABLES that names the tunable already
// (glibc.malloc.hugetlb=0 turns it off), a failed exec, an older glibc (which ignores the name) or
// LD_PRELOAD (valgrind's tools run the program that way and would not follow the exec) leave the
// run as it was.
void HugePagesExec(char **argv) {
#if defined(__GLIBC__) && defined(__linux__)
  const char *tun = std::getenv("GLIBC_TUNABLES"), *pre = std::getenv("LD_PRELOAD");
  if ((tun && std::strstr(tun, "glibc.malloc.hugetlb")) || (pre && pre[0])) return;
  std::string v = tun && tun[0] ? std::string(tun) + ":glibc.malloc.hugetlb=1" : std::string("glibc.malloc.hugetlb=1");
  if (setenv("GLIBC_TUNABLES", v.c_str(), 1)) return;
  execv("/proc/self/exe", argv);
  // not executed: the run goes on as it is, without the tunable
  if (tun) setenv("GLIBC_TUNABLES", tun, 1);
  else unsetenv("GLIBC_TUNABLES");
#else
  (void)argv;
#endif
}

// The driver after MPI's start: its exit status.
int Main(int argc, char **argv) {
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
}  // namespace

int main(int argc, char **argv) {
  HugePagesExec(argv);
  // MPI with its threads funnelled: the snapshots are completed by a thread of rank 0 that makes
  // no MPI call (io::BackgroundCommit), which MPI_THREAD_SINGLE, what PetscInitialize asks for,
  // does not allow; PETSc then leaves MPI_Finalize to the driver.
  int provided = MPI_THREAD_SINGLE;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return 1;
  const int status = Main(argc, argv);
  MPI_Finalize();
  return status;
}
