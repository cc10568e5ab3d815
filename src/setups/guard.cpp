// Resource guard of the setups (issue 10 item 3): before a setup allocates its particles, their
// count must fit 64-bit arithmetic and PETSc's 32-bit indices, and the memory a run of that many
// particles needs (MemoryEstimate) must fit the memory available or -max_memory.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "setups/setups.hpp"

namespace spmhd {

namespace {
// Bytes this node can still give: MemAvailable of /proc/meminfo (sysconf's available pages where it
// is missing), lowered to the cgroup v2 limit minus its usage when the process runs under one.
double NodeAvailableBytes() {
  double avail = -1;
  if (FILE *f = std::fopen("/proc/meminfo", "r")) {
    char line[256];
    while (std::fgets(line, sizeof(line), f)) {
      unsigned long long kb;
      if (std::sscanf(line, "MemAvailable: %llu kB", &kb) == 1) avail = 1024.0 * (double)kb;
    }
    std::fclose(f);
  }
  if (avail < 0) avail = (double)sysconf(_SC_AVPHYS_PAGES) * (double)sysconf(_SC_PAGESIZE);
  unsigned long long lim, cur;
  FILE *fm = std::fopen("/sys/fs/cgroup/memory.max", "r"), *fc = std::fopen("/sys/fs/cgroup/memory.current", "r");
  if (fm && fc && std::fscanf(fm, "%llu", &lim) == 1 && std::fscanf(fc, "%llu", &cur) == 1 && lim > cur)
    avail = std::min(avail, (double)(lim - cur));
  if (fm) std::fclose(fm);
  if (fc) std::fclose(fc);
  return avail;
}

// "3.2 GiB" style.
std::string Bytes(double b) {
  const char *unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int k = 0;
  while (b >= 1024 && k < 6) {
    b /= 1024;
    ++k;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.3g %s", b, unit[k]);
  return buf;
}
}  // namespace

PetscInt64 CountProduct(std::initializer_list<PetscInt64> factors) {
  PetscInt64 p = 1;
  for (PetscInt64 f : factors)
    if (f < 0 || __builtin_mul_overflow(p, f, &p)) return -1;
  return p;
}

PetscInt64 CountSum(PetscInt64 a, PetscInt64 b) {
  PetscInt64 s;
  return a < 0 || b < 0 || __builtin_add_overflow(a, b, &s) ? -1 : s;
}

double MemoryEstimate(const Params &par, PetscInt nvar, PetscInt64 N, PetscMPIInt nranks) {
  const double nneigh = kernels::LatticeNeighbours(par.kernel, par.hfact, par.skin, (int)par.dim);
  // Per particle: 490 B + 76 B per state real (the swarm's state, rate and aux fields, the local
  // and ghost copies, RK stage vectors) + 1.5 B per neighbour (the packed list); per rank 96 MiB
  // (PETSc, MPI, HDF5) and the lattice a setup lists whole on every rank (3 reals per particle).
  // Fitted to the peak RSS of one rank at N = 1e6 (bench/memory.sh's run, 2026-12-23; the estimate
  // in brackets): 3D lattice M4, one RK4 step 1.17 KiB (1.24), Wendland C6 1.31 KiB (1.38), 2D
  // Orszag-Tang RK4 1.32 KiB (1.37), 3D Orszag-Tang slab leapfrog 0.95 KiB (1.50).
  return (double)N * (490.0 + 76.0 * (double)nvar + 1.5 * nneigh) + (double)nranks * (96.0 * 1048576.0 + 24.0 * (double)N);
}

PetscErrorCode SetupGuard(SetupContext *sc, const char *options, PetscInt64 N) {
  PetscFunctionBegin;
  PetscCheck(N >= 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: the particle count overflows 64-bit integers", options);
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(sc->comm, &size));
  const double need = MemoryEstimate(*sc->par, sc->nvar, N, size);
  double limit = sc->max_memory;
  std::string what = "the -max_memory limit of ";
  if (!(limit > 0)) {
    // One reader per node: the ranks on a node share its memory.
    MPI_Comm node;
    PetscMPIInt nrank;
    PetscCallMPI(MPI_Comm_split_type(sc->comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node));
    PetscCallMPI(MPI_Comm_rank(node, &nrank));
    PetscCallMPI(MPI_Comm_free(&node));
    double mine = nrank == 0 ? NodeAvailableBytes() : 0;
    PetscCallMPI(MPI_Allreduce(&mine, &limit, 1, MPI_DOUBLE, MPI_SUM, sc->comm));
    what = "the memory available (MemAvailable in /proc/meminfo; -max_memory GiB sets another limit), ";
  }
  PetscCheck(need <= limit, sc->comm, PETSC_ERR_MEM, "%s: %.4g particles need about %s, more than %s%s", options, (double)N,
             Bytes(need).c_str(), what.c_str(), Bytes(limit).c_str());
  // Vec and DMSwarm sizes are PetscInt.
  PetscCheck((double)N * (double)std::max<PetscInt>(sc->nvar, 1) <= (double)PETSC_MAX_INT, sc->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "%s: %.4g particles x %" PetscInt_FMT " state reals exceed PETSc's %d-bit index range (PetscInt max %" PetscInt_FMT ")", options,
             (double)N, sc->nvar, (int)(8 * sizeof(PetscInt)), (PetscInt)PETSC_MAX_INT);
  PetscFunctionReturn(0);
}

}  // namespace spmhd
