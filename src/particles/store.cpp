#include "particles/store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/tight.hpp"

namespace spmhd {

using namespace fields;

namespace {

// The bits of v (< 2^21) spread out to every third bit: interleaving three of them gives the Morton
// (Z-order) index of a 3D grid point (Morton 1966; the masks as in Raman & Wise 2008).
inline uint64_t Spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// Particles are ordered along the Z-order curve of a grid kSortSub times finer than the DMDA cells
// (as they were before their rounding to the ranks: order_dx_, the same on every rank count),
// so that a particle's neighbours lie close to it in memory (the pair loops then hit the cache).
constexpr PetscInt64 kSortSub = 4;
constexpr PetscInt64 kMortonMax = PetscInt64(1) << 21;  // Spread3 takes 21 bits per axis
// Scratch of the reordering, bytes per particle (4 doubles: under the force pass's own work arrays).
constexpr size_t kSortScratch = 32;

// a[p * rec, + W) <- a[perm[p] * rec, + W) for p < n, through t (W bytes per particle); W = 0: w.
template <size_t W>
void GatherColumns(char *a, size_t rec, const PetscInt *perm, PetscInt n, char *t, size_t w = W) {
  const size_t ww = W ? W : w;
  for (PetscInt p = 0; p < n; ++p) std::memcpy(t + ww * p, a + rec * perm[p], ww);
  for (PetscInt p = 0; p < n; ++p) std::memcpy(a + rec * p, t + ww * p, ww);
}

}  // namespace

ParticleStore::~ParticleStore() { (void)Destroy(); }

PetscErrorCode ParticleStore::Destroy() {
  PetscFunctionBegin;
  if (swarm) PetscCall(DMDestroy(&swarm));
  if (da) PetscCall(DMDestroy(&da));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticleStore::Create(MPI_Comm comm, const Domain &dom, const std::array<PetscReal, 3> &grid_lo,
                                     const std::array<PetscReal, 3> &grid_hi, PetscReal cell_min, PetscInt nv, PetscInt na,
                                     const char *prefix) {
  PetscFunctionBegin;
  comm_ = comm;
  dom_ = dom;
  glo_ = grid_lo;
  ghi_ = grid_hi;
  nvar = nv;
  naux = na;
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  PetscCallMPI(MPI_Comm_size(comm, &size_));
  PetscCheck(cell_min > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "cell size must be positive (got %g)", (double)cell_min);
  for (int d = 0; d < 3; ++d) {
    if (d < dom.dim) {
      M_[d] = std::max<PetscInt>(1, (PetscInt)std::floor((ghi_[d] - glo_[d]) / cell_min));
    } else {
      M_[d] = 1;
    }
  }
  // Need at least one cell per rank along each axis the DMDA splits; PETSc chooses the split.
  DMBoundaryType bt[3];
  for (int d = 0; d < 3; ++d) bt[d] = (d < dom.dim && dom.periodic[d]) ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_NONE;
  PetscInt ncells = M_[0] * M_[1] * M_[2];
  PetscCheck(ncells >= size_, comm, PETSC_ERR_ARG_OUTOFRANGE,
             "the DMDA cell grid has %" PetscInt_FMT " cells (cell size >= kernel support %g) but %d ranks: use fewer ranks or a larger problem",
             ncells, (double)cell_min, size_);
  // procs: the process grid (PETSC_DECIDE: PETSc's choice for these cells, or -da_processors_*);
  // from_options: the DMDA options apply (-da_grid_*, -da_refine, ...: only the first time, since
  // the re-created grid below takes the cells and ranks that they gave).
  auto create = [&](const PetscInt procs[3], bool from_options) -> PetscErrorCode {
    PetscFunctionBegin;
    if (dom.dim == 1) {
      PetscCall(DMDACreate1d(comm, bt[0], M_[0], 1, 0, nullptr, &da));
    } else if (dom.dim == 2) {
      PetscCall(DMDACreate2d(comm, bt[0], bt[1], DMDA_STENCIL_BOX, M_[0], M_[1], procs[0], procs[1], 1, 0, nullptr, nullptr, &da));
    } else {
      PetscCall(DMDACreate3d(comm, bt[0], bt[1], bt[2], DMDA_STENCIL_BOX, M_[0], M_[1], M_[2], procs[0], procs[1], procs[2], 1, 0, nullptr,
                             nullptr, nullptr, &da));
    }
    PetscCall(DMSetOptionsPrefix(da, prefix));
    if (from_options) PetscCall(DMSetFromOptions(da));
    PetscCall(DMSetUp(da));
    PetscFunctionReturn(0);
  };
  const PetscInt decide[3] = {PETSC_DECIDE, PETSC_DECIDE, PETSC_DECIDE};
  PetscCall(create(decide, true));
  PetscInt m, n, p;  // the cells as the DMDA has them (-da_grid_* may set them) and its process grid
  PetscCall(DMDAGetInfo(da, nullptr, &M_[0], &M_[1], &M_[2], &m, &n, &p, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr));
  order_M_ = M_;  // the cells before the rounding below (rank-count independent)
  {
    // Equal blocks: along each axis that the grid splits, the cells are rounded down to a multiple
    // of the ranks along it (cells only grow, so each still holds the kernel support). An odd
    // count on 2 ranks gave unequal blocks: 17 cells on options/orszag_tang.opts -dim 3 -nx 48
    // -nz 28 held 34 272 and 30 464 particles, and 15 on options/sedov.opts -nx 42 put the
    // centred blast on one rank's side of the boundary.
    const PetscInt procs[3] = {m, n, p};
    bool even = true;
    for (int d = 0; d < dom.dim; ++d)
      if (procs[d] > 1 && M_[d] % procs[d] != 0) {
        M_[d] = M_[d] / procs[d] * procs[d];
        even = false;
      }
    if (!even) {
      PetscCall(DMDestroy(&da));
      PetscCall(create(procs, false));
      PetscCall(DMDAGetInfo(da, nullptr, &M_[0], &M_[1], &M_[2], &m, &n, &p, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr));
    }
  }
  PetscCall(DMDASetUniformCoordinates(da, glo_[0], ghi_[0], glo_[1], ghi_[1], glo_[2], ghi_[2]));
  procs_ = {m, dom.dim > 1 ? n : 1, dom.dim > 2 ? p : 1};
  const PetscInt *lxyz[3] = {nullptr, nullptr, nullptr};
  PetscCall(DMDAGetOwnershipRanges(da, &lxyz[0], &lxyz[1], &lxyz[2]));
  for (int d = 0; d < 3; ++d) {
    dx_[d] = (ghi_[d] - glo_[d]) / (PetscReal)M_[d];
    order_dx_[d] = (ghi_[d] - glo_[d]) / (PetscReal)order_M_[d];
    cell_to_proc_[d].assign(M_[d], 0);
    proc_start_[d].assign(procs_[d] + 1, 0);
    for (PetscInt q = 0; q < procs_[d]; ++q) {
      PetscInt cnt = (d < dom.dim) ? lxyz[d][q] : 1;
      proc_start_[d][q + 1] = proc_start_[d][q] + cnt;
      for (PetscInt c = proc_start_[d][q]; c < proc_start_[d][q + 1]; ++c) cell_to_proc_[d][c] = q;
    }
  }

  PetscCall(DMCreate(comm, &swarm));
  PetscCall(DMSetOptionsPrefix(swarm, prefix));
  PetscCall(DMSetType(swarm, DMSWARM));
  PetscCall(DMSetDimension(swarm, dom.dim));
  PetscCall(DMSwarmSetType(swarm, DMSWARM_BASIC));
  PetscCall(DMSwarmSetCellDM(swarm, da));
  PetscCall(DMSwarmInitializeFieldRegister(swarm));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kState, nvar, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kGid, 1, PETSC_INT64));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kMass, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kFlag, 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kAux, naux, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(swarm, kRate, nvar, PETSC_REAL));
  PetscCall(DMSwarmFinalizeFieldRegister(swarm));
  PetscCall(DMSwarmSetLocalSizes(swarm, 0, 1024));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticleStore::LocalSize(PetscInt *n) const {
  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(swarm, n));
  PetscFunctionReturn(0);
}

PetscErrorCode ParticleStore::Add(PetscInt n, const PetscReal *state, const PetscInt64 *gid, const PetscReal *m,
                                  const PetscInt *flag, const PetscReal *aux) {
  PetscFunctionBegin;
  PetscInt n0;
  PetscCall(DMSwarmGetLocalSize(swarm, &n0));
  PetscCall(DMSwarmAddNPoints(swarm, n));
  SwarmField<PetscReal> s, ms, ax, rt;
  SwarmField<PetscInt64> g;
  SwarmField<PetscInt> f;
  PetscCall(s.Get(swarm, kState));
  PetscCall(g.Get(swarm, kGid));
  PetscCall(ms.Get(swarm, kMass));
  PetscCall(f.Get(swarm, kFlag));
  PetscCall(ax.Get(swarm, kAux));
  PetscCall(rt.Get(swarm, kRate));
  std::copy(state, state + n * nvar, s.data() + n0 * nvar);
  std::copy(gid, gid + n, g.data() + n0);
  std::copy(m, m + n, ms.data() + n0);
  std::copy(flag, flag + n, f.data() + n0);
  std::copy(aux, aux + n * naux, ax.data() + n0 * naux);
  std::fill(rt.data() + n0 * nvar, rt.data() + (n0 + n) * nvar, 0.0);
  PetscCall(rt.Restore());
  PetscCall(ax.Restore());
  PetscCall(f.Restore());
  PetscCall(ms.Restore());
  PetscCall(g.Restore());
  PetscCall(s.Restore());
  PetscFunctionReturn(0);
}

PetscMPIInt ParticleStore::OwnerRank(const PetscReal x[3]) const {
  PetscInt q[3] = {0, 0, 0};
  for (int d = 0; d < dom_.dim; ++d) {
    PetscInt c = (PetscInt)std::floor((x[d] - glo_[d]) / dx_[d]);
    c = std::min(std::max<PetscInt>(c, 0), M_[d] - 1);
    q[d] = cell_to_proc_[d][c];
  }
  return (PetscMPIInt)(q[0] + procs_[0] * (q[1] + procs_[1] * q[2]));
}

void ParticleStore::RankBox(PetscMPIInt r, PetscReal lo[3], PetscReal hi[3]) const {
  PetscInt q[3] = {r % procs_[0], (r / procs_[0]) % procs_[1], r / (procs_[0] * procs_[1])};
  for (int d = 0; d < 3; ++d) {
    if (d < dom_.dim) {
      lo[d] = glo_[d] + dx_[d] * (PetscReal)proc_start_[d][q[d]];
      hi[d] = glo_[d] + dx_[d] * (PetscReal)proc_start_[d][q[d] + 1];
      if (!dom_.periodic[d]) {  // outermost ranks own everything beyond the grid box too
        if (proc_start_[d][q[d]] == 0) lo[d] = -PETSC_MAX_REAL;
        if (proc_start_[d][q[d] + 1] == M_[d]) hi[d] = PETSC_MAX_REAL;
      }
    } else {
      lo[d] = -PETSC_MAX_REAL;
      hi[d] = PETSC_MAX_REAL;
    }
  }
}

bool ParticleStore::WrapPosition(PetscReal x[3]) const {
  bool moved = false;
  for (int d = 0; d < dom_.dim; ++d) {
    if (!dom_.periodic[d]) continue;
    const PetscReal L = dom_.L(d);
    if (x[d] < dom_.lo[d] || x[d] >= dom_.hi[d]) {
      x[d] = dom_.lo[d] + (x[d] - dom_.lo[d]) - L * std::floor((x[d] - dom_.lo[d]) / L);
      if (x[d] >= dom_.hi[d]) x[d] = dom_.lo[d];  // rounding of x = hi - tiny
      moved = true;
    }
  }
  return moved;
}

PetscErrorCode ParticleStore::WrapAndAssign() {
  PetscFunctionBegin;
  PetscInt n;
  SwarmField<PetscReal> s;
  SwarmField<PetscInt> rk;
  PetscCall(DMSwarmGetLocalSize(swarm, &n));
  PetscCall(s.Get(swarm, kState));
  PetscCall(rk.Get(swarm, DMSwarmField_rank));
  for (PetscInt p = 0; p < n; ++p) {
    PetscReal *x = s.data() + p * nvar;
    WrapPosition(x);
    rk[p] = OwnerRank(x);
  }
  PetscCall(rk.Restore());
  PetscCall(s.Restore());
  PetscFunctionReturn(0);
}

// Permute every swarm field so that local particles are in Z order of the sub-cell grid, then by global id:
// neighbours sit close in memory (cache locality of the pair loops) and the order is a
// deterministic function of the state, so runs and restarts reproduce to the last bit.
PetscErrorCode ParticleStore::SortZOrder() {
  PetscFunctionBegin;
  PetscInt n;
  PetscCall(DMSwarmGetLocalSize(swarm, &n));
  SwarmField<PetscInt64> gf;
  SwarmField<PetscReal> sf;
  PetscCall(gf.Get(swarm, kGid));
  PetscCall(sf.Get(swarm, kState));
  const PetscInt64 *g = gf.data();
  struct Key {
    PetscInt64 z, gid;
    PetscInt p;
    bool operator<(const Key &o) const { return z != o.z ? z < o.z : gid < o.gid; }
  };
  std::vector<Key> key = TightArray<Key>(n);  // contiguous records: the sort reads no other array
  for (PetscInt p = 0; p < n; ++p) {
    PetscInt64 c[3] = {0, 0, 0};
    for (int d = 0; d < dom_.dim; ++d) {
      const PetscInt64 cd = (PetscInt64)std::floor((sf[p * nvar + d] - glo_[d]) / order_dx_[d] * kSortSub);
      c[d] = std::min(std::max<PetscInt64>(cd, 0), std::min<PetscInt64>(kSortSub * order_M_[d], kMortonMax) - 1);  // no wrap past 21 bits
    }
    key[p] = {(PetscInt64)(Spread3(c[0]) | Spread3(c[1]) << 1 | Spread3(c[2]) << 2), g[p], p};
  }
  PetscCall(sf.Restore());
  PetscCall(gf.Restore());
  if (std::is_sorted(key.begin(), key.end())) PetscFunctionReturn(0);
  std::sort(key.begin(), key.end());
  std::vector<PetscInt> perm = TightArray<PetscInt>(n);
  for (PetscInt p = 0; p < n; ++p) perm[p] = key[p].p;
  std::vector<Key>().swap(key);  // freed before the scratch below
  // Each field permuted (record p <- record perm[p]) as a gather of a few columns at a time through
  // one scratch of kSortScratch bytes per particle, then copied back: the gather reads near
  // sequentially, since a step moves few particles far in the order (most shift by a few places),
  // where following the permutation's cycles in place jumped through the whole field (at 4.5e6
  // particles 1.2-2.6 s a step for the six fields, against 0.3 s for this). A copy of a whole field
  // would be the largest allocation of the step (11 doubles per particle for the state).
  const char *names[] = {kState, kGid, kMass, kFlag, kAux, kRate};
  std::vector<char> tmp = TightArray<char>((size_t)n * kSortScratch);
  for (const char *name : names) {
    PetscInt bs;
    PetscDataType type;
    char *a;
    size_t sz;
    PetscCall(DMSwarmGetField(swarm, name, &bs, &type, (void **)&a));
    PetscCall(PetscDataTypeGetSize(type, &sz));
    const size_t rec = sz * (size_t)bs, cols = std::max<size_t>(1, kSortScratch / sz);
    for (size_t c0 = 0; c0 < (size_t)bs; c0 += cols) {
      const size_t off = c0 * sz, w = std::min(cols, (size_t)bs - c0) * sz;
      switch (w) {  // the common widths as constants, so that each copy is a move, not a call
        case 4: GatherColumns<4>(a + off, rec, perm.data(), n, tmp.data()); break;
        case 8: GatherColumns<8>(a + off, rec, perm.data(), n, tmp.data()); break;
        case 16: GatherColumns<16>(a + off, rec, perm.data(), n, tmp.data()); break;
        case 24: GatherColumns<24>(a + off, rec, perm.data(), n, tmp.data()); break;
        case 32: GatherColumns<32>(a + off, rec, perm.data(), n, tmp.data()); break;
        default: GatherColumns<0>(a + off, rec, perm.data(), n, tmp.data(), w);
      }
    }
    PetscCall(DMSwarmRestoreField(swarm, name, &bs, &type, (void **)&a));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode ParticleStore::Migrate(PetscBool *sizes_changed) {
  PetscFunctionBegin;
  PetscInt nbefore, nafter;
  PetscCall(DMSwarmGetLocalSize(swarm, &nbefore));
  PetscCall(WrapAndAssign());
  PetscCall(DMSwarmMigrate(swarm, PETSC_TRUE));
  PetscCall(DMSwarmGetLocalSize(swarm, &nafter));
  PetscInt64 nloc = nafter, nglob = 0;
  PetscCallMPI(MPI_Allreduce(&nloc, &nglob, 1, MPIU_INT64, MPI_SUM, comm_));
  if (nglobal_ == 0) nglobal_ = nglob;
  PetscCheck(nglob == nglobal_, comm_, PETSC_ERR_PLIB, "particle migration lost particles: %" PetscInt64_FMT " of %" PetscInt64_FMT " remain",
             nglob, nglobal_);
  PetscCall(SortZOrder());
  if (sizes_changed) {
    PetscMPIInt local = nbefore != nafter, any = 0;
    PetscCallMPI(MPI_Allreduce(&local, &any, 1, MPI_INT, MPI_LOR, comm_));
    *sizes_changed = any ? PETSC_TRUE : PETSC_FALSE;
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
