// Particles made outside spmhd, in a periodic box:
//   -setup file -ic_file F.h5   the SWIFT HDF5 layout (src/io/swift_ic.hpp), as SWIFT's example
//                               scripts write it (e.g. examples/ics/orszag_tang_ic.py);
//   -setup caller               the arrays of a coupling code (SpmhdSetParticles).
// Choices: dim from -dim, else the file's /Header Dimension (SpmhdParticles.dim), else 3; the box
// [0, BoxSize) ([lo, hi)), periodic along every active axis (PeriodicBoundariesOn = 0 is refused);
// gamma from -eos_gamma (default 5/3, as SWIFT's); a field (-mhd) when B or A is given; t_final from
// -t_final (required with -setup file; default 0 with -setup caller, whose code drives SpmhdStep).
// SmoothingLength is the starting guess of h, which the density pass iterates with the run's kernel.
// ParticleIDs are any distinct integers forming one contiguous range (SWIFT's scripts use 1..N);
// spmhd's id is ParticleIDs minus its minimum. A becomes the periodic part A' of the vector
// potential (no uniform background field).
#include <algorithm>
#include <cmath>
#include <limits>

#include "io/swift_ic.hpp"
#include "setups/setups.hpp"

namespace spmhd {

namespace {
enum Arr : int { kX = 0, kV, kM, kU, kH, kId, kB, kA, kNumArr };

// The name of array k in messages: the SWIFT dataset (file) or the SpmhdParticles member.
const char *ArrName(const ExternalParticles &p, int k) {
  static const char *const file[kNumArr] = {"dataset /PartType0/Coordinates",   "dataset /PartType0/Velocities",
                                            "dataset /PartType0/Masses",        "dataset /PartType0/InternalEnergy",
                                            "dataset /PartType0/SmoothingLength", "dataset /PartType0/ParticleIDs",
                                            "dataset /PartType0/MagneticFluxDensities", "dataset /PartType0/MagneticVectorPotentials"};
  static const char *const api[kNumArr] = {"x", "v", "m", "u", "h", "id", "B", "A"};
  return p.file ? file[k] : api[k];
}

// Which optional arrays the particles carry, the same on every rank (ranks without particles may
// omit them; a rank with particles must give what another gives).
PetscErrorCode AgreeOptional(MPI_Comm comm, const ExternalParticles &p, PetscBool has[3]) {
  PetscFunctionBegin;
  const PetscBool mine[3] = {p.has_id, p.has_B, p.has_A};
  int v[6];
  for (int k = 0; k < 3; ++k) {
    v[k] = mine[k] ? 1 : 0;
    v[3 + k] = p.Count() > 0 && !mine[k] ? 1 : 0;
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, v, 6, MPI_INT, MPI_MAX, comm));
  const int arr[3] = {kId, kB, kA};
  for (int k = 0; k < 3; ++k) {
    PetscCheck(!(v[k] && v[3 + k]), comm, PETSC_ERR_ARG_WRONG, "%s: %s is given on some ranks and not on others", p.source.c_str(),
               ArrName(p, arr[k]));
    has[k] = v[k] ? PETSC_TRUE : PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

// Global ids 0..N-1. Given ids minus their minimum must be a permutation of 0..N-1: each id goes to
// the rank owning its slot of an even split (owner of g: ((g + 1) size - 1) / N), which marks the
// slots. Without ids: the rank's offset plus the local index.
PetscErrorCode GlobalIds(MPI_Comm comm, const ExternalParticles &p, PetscBool has_id, PetscInt64 N, PetscInt64 offset,
                         std::vector<PetscInt64> *gid) {
  PetscFunctionBegin;
  const PetscInt n = p.Count();
  gid->resize(n);
  if (!has_id) {
    for (PetscInt i = 0; i < n; ++i) (*gid)[i] = offset + i;
    PetscFunctionReturn(0);
  }
  PetscMPIInt size, rank;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscInt64 idmin = std::numeric_limits<PetscInt64>::max();
  for (PetscInt64 id : p.id) idmin = std::min(idmin, id);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &idmin, 1, MPIU_INT64, MPI_MIN, comm));
  int bad = 0;
  for (PetscInt i = 0; i < n; ++i) {
    (*gid)[i] = p.id[i] - idmin;
    if ((*gid)[i] >= N) bad = 1;
  }
  std::vector<PetscMPIInt> scount(size, 0), rcount(size), sdispl(size, 0), rdispl(size, 0);
  std::vector<PetscMPIInt> owner(n);
  for (PetscInt i = 0; i < n && !bad; ++i) scount[owner[i] = (PetscMPIInt)((((*gid)[i] + 1) * size - 1) / N)]++;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
  PetscCheck(!bad, comm, PETSC_ERR_ARG_WRONG, "%s: %s do not form one contiguous range of %" PetscInt64_FMT " distinct integers",
             p.source.c_str(), ArrName(p, kId), N);
  PetscCallMPI(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm));
  for (int r = 1; r < size; ++r) {
    sdispl[r] = sdispl[r - 1] + scount[r - 1];
    rdispl[r] = rdispl[r - 1] + rcount[r - 1];
  }
  std::vector<PetscInt64> send(std::max<PetscInt>(n, 1)), recv(std::max<PetscMPIInt>(rdispl[size - 1] + rcount[size - 1], 1));
  {
    std::vector<PetscMPIInt> pos(sdispl);
    for (PetscInt i = 0; i < n; ++i) send[pos[owner[i]]++] = (*gid)[i];
  }
  PetscCallMPI(MPI_Alltoallv(send.data(), scount.data(), sdispl.data(), MPIU_INT64, recv.data(), rcount.data(), rdispl.data(), MPIU_INT64, comm));
  const PetscInt64 begin = N * rank / size, end = N * (rank + 1) / size;
  std::vector<char> seen((size_t)(end - begin), 0);
  for (PetscMPIInt j = 0; j < rdispl[size - 1] + rcount[size - 1]; ++j) {
    char &s = seen[(size_t)(recv[j] - begin)];
    if (s) bad = 1;
    s = 1;
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPI_INT, MPI_MAX, comm));
  PetscCheck(!bad, comm, PETSC_ERR_ARG_WRONG, "%s: %s holds duplicates", p.source.c_str(), ArrName(p, kId));
  PetscFunctionReturn(0);
}
}  // namespace

PetscErrorCode ExternalParticlesSetup(SetupContext *sc, const ExternalParticles &p, PetscReal t_final) {
  PetscFunctionBegin;
  MPI_Comm comm = sc->comm;
  const char *src = p.source.c_str();
  // The box and the dimension are the same on every rank.
  PetscReal lim[14] = {(PetscReal)p.dim, -(PetscReal)p.dim};
  for (int d = 0; d < 3; ++d) {
    lim[2 + 4 * d] = p.lo[d];
    lim[3 + 4 * d] = -p.lo[d];
    lim[4 + 4 * d] = p.hi[d];
    lim[5 + 4 * d] = -p.hi[d];
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, lim, 14, MPIU_REAL, MPI_MAX, comm));
  for (int k = 0; k < 14; k += 2)
    PetscCheck(lim[k] == -lim[k + 1], comm, PETSC_ERR_ARG_WRONG, "%s: the dimension or the box differs between ranks", src);
  PetscBool has[3];
  PetscCall(AgreeOptional(comm, p, has));
  const PetscBool has_id = has[0], has_B = has[1], has_A = has[2];
  if (SetupDefaults(sc, 5.0 / 3.0, t_final, has_B || has_A ? PETSC_TRUE : PETSC_FALSE, p.dim)) PetscFunctionReturn(0);

  InitialConditions &ic = *sc->ic;
  const Params &par = *sc->par;
  const int dim = (int)par.dim;
  for (int d = 0; d < dim; ++d)
    PetscCheck(p.hi[d] > p.lo[d], comm, PETSC_ERR_ARG_OUTOFRANGE, "%s: the box has no extent along %c (%s)", src, "xyz"[d],
               p.file ? "/Header attribute BoxSize" : "lo, hi");
  if (par.mhd.on && par.mhd.formulation == Formulation::B)
    PetscCheck(has_B, comm, PETSC_ERR_ARG_INCOMP, "%s: -mhd_formulation b needs the magnetic field (%s)", src, ArrName(p, kB));
  if (par.mhd.on && par.mhd.formulation == Formulation::VectorPotential)
    PetscCheck(has_A, comm, PETSC_ERR_ARG_INCOMP, "%s: -mhd_formulation vector_potential needs the vector potential (%s)", src, ArrName(p, kA));

  // Values: finite, m > 0, h > 0, u >= 0. Collective: the first offending particle in global order.
  const PetscInt n = p.Count();
  PetscInt64 offset = 0, N = n, nl = n;
  PetscCallMPI(MPI_Exscan(&nl, &offset, 1, MPIU_INT64, MPI_SUM, comm));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (!rank) offset = 0;
  PetscCallMPI(MPI_Allreduce(&nl, &N, 1, MPIU_INT64, MPI_SUM, comm));
  PetscCheck(N > 0, comm, PETSC_ERR_ARG_WRONG, "%s: no particles", src);
  const PetscInt64 none = std::numeric_limits<PetscInt64>::max();
  PetscInt64 first = none;  // (global index) * kNumArr + array
  auto bad = [&](PetscInt i, int k) { first = std::min(first, (offset + i) * kNumArr + k); };
  for (PetscInt i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(p.x[3 * i + d])) bad(i, kX);
      if (!std::isfinite(p.v[3 * i + d])) bad(i, kV);
      if (has_B && !std::isfinite(p.B[3 * i + d])) bad(i, kB);
      if (has_A && !std::isfinite(p.A[3 * i + d])) bad(i, kA);
    }
    if (!(p.m[i] > 0) || !std::isfinite(p.m[i])) bad(i, kM);
    if (!(p.u[i] >= 0) || !std::isfinite(p.u[i])) bad(i, kU);
    if (!(p.h[i] > 0) || !std::isfinite(p.h[i])) bad(i, kH);
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPIU_INT64, MPI_MIN, comm));
  PetscCheck(first == none, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "%s: %s is out of range (not finite, or m, h <= 0 or u < 0) at particle %" PetscInt64_FMT, src,
             ArrName(p, (int)(first % kNumArr)), first / kNumArr);
  PetscCall(GlobalIds(comm, p, has_id, N, offset, &ic.gid));

  for (PetscInt i = 0; i < n; ++i) {
    PetscReal x[3];
    for (int d = 0; d < 3; ++d) x[d] = d < dim ? p.x[3 * i + d] : 0.0;  // inactive axes: coordinate 0
    if (has_B) ic.Push(x, &p.v[3 * i], p.u[i], p.m[i], p.h[i], 0, &p.B[3 * i]);
    else ic.Push(x, &p.v[3 * i], p.u[i], p.m[i], p.h[i], 0);
  }
  if (has_A) ic.A = p.A;
  ic.has_A = has_A;
  ic.dom.dim = dim;
  for (int d = 0; d < 3; ++d) {
    ic.dom.lo[d] = d < dim ? p.lo[d] : 0.0;
    ic.dom.hi[d] = d < dim ? p.hi[d] : 1.0;
    ic.dom.periodic[d] = PETSC_TRUE;
  }
  ic.grid_lo = ic.dom.lo;
  ic.grid_hi = ic.dom.hi;
  PetscFunctionReturn(0);
}

PetscErrorCode SetupFile(SetupContext *sc) {
  PetscFunctionBegin;
  char path[PETSC_MAX_PATH_LEN] = "";
  PetscBool set;
  PetscOptionsBegin(sc->comm, sc->prefix, "Initial conditions from a SWIFT-layout HDF5 file (-setup file)", "Setup");
  PetscCall(PetscOptionsString("-ic_file", "HDF5 file: /Header BoxSize, /PartType0/Coordinates, Velocities, Masses, InternalEnergy, "
                               "SmoothingLength, ParticleIDs [, MagneticFluxDensities, MagneticVectorPotentials]", "", path, path, sizeof(path), &set));
  PetscOptionsEnd();
  const bool build = sc->phase == SetupContext::Phase::Build;
  if (!set) {  // -help lists the setup's option; a run needs it
    PetscCheck(!build, sc->comm, PETSC_ERR_ARG_WRONG, "-setup file needs -ic_file F.h5");
    SetupDefaults(sc, 5.0 / 3.0, 0, PETSC_FALSE, 3);
    PetscFunctionReturn(0);
  }
  if (build) {
    PetscCall(PetscOptionsHasName(nullptr, sc->prefix, "-t_final", &set));
    PetscCheck(set, sc->comm, PETSC_ERR_ARG_WRONG, "-setup file: give -t_final (-ic_file %s carries no end time)", path);
  }
  io::SwiftIC f;
  PetscCall(io::ReadSwiftIC(sc->comm, path, build ? PETSC_TRUE : PETSC_FALSE, &f));
  ExternalParticles p;
  p.source = std::string("-ic_file ") + path;
  p.file = PETSC_TRUE;
  p.dim = f.dim ? f.dim : 3;
  for (int d = 0; d < 3; ++d) p.hi[d] = (PetscReal)f.box[d];
  p.has_id = PETSC_TRUE;
  p.has_B = f.has_B;
  p.has_A = f.has_A;
  p.id = std::move(f.id);
  p.x = std::move(f.x);
  p.v = std::move(f.v);
  p.m = std::move(f.m);
  p.u = std::move(f.u);
  p.h = std::move(f.h);
  p.B = std::move(f.B);
  p.A = std::move(f.A);
  PetscCall(ExternalParticlesSetup(sc, p, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SetupCaller(SetupContext *sc) {
  PetscFunctionBegin;
  if (!sc->external) {  // listed by -help; a run needs the particles
    PetscCheck(sc->phase == SetupContext::Phase::Defaults, sc->comm, PETSC_ERR_ARG_WRONG,
               "-setup caller: no particles were handed over (SpmhdSetParticles)");
    SetupDefaults(sc, 5.0 / 3.0, 0, PETSC_FALSE, 3);
    PetscFunctionReturn(0);
  }
  PetscCall(ExternalParticlesSetup(sc, *sc->external, 0));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
