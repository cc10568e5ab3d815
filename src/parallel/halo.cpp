#include "parallel/halo.hpp"

#include "core/tight.hpp"

#include <algorithm>
#include <cmath>

namespace spmhd {

Halo::~Halo() {
  (void)Reset();
  for (auto &u : units_) MPI_Type_free(&u.second);
}

PetscErrorCode Halo::Reset() {
  PetscFunctionBegin;
  PetscCall(SelectAll());
  if (sf_) PetscCall(PetscSFDestroy(&sf_));
  nghost_ = 0;
  shift_.clear();
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::Unit(PetscInt k, MPI_Datatype *t) const {
  PetscFunctionBegin;
  // One real: the basic type itself. PetscSF takes a contiguous type of one real for the same
  // unit and would reuse its communication (which has no arithmetic) for ReduceSum's MPI_SUM.
  if (k == 1) {
    *t = MPIU_REAL;
    PetscFunctionReturn(0);
  }
  auto it = units_.find(k);
  if (it == units_.end()) {
    MPI_Datatype u;
    PetscCallMPI(MPI_Type_contiguous((PetscMPIInt)k, MPIU_REAL, &u));
    PetscCallMPI(MPI_Type_commit(&u));
    it = units_.emplace(k, u).first;
  }
  *t = it->second;
  PetscFunctionReturn(0);
}

namespace {
// Distance from point y to the axis-aligned box [lo, hi] along the active axes.
inline PetscReal BoxDistance(const PetscReal y[3], const PetscReal lo[3], const PetscReal hi[3], int dim) {
  return std::sqrt(BoxDistance2(y, lo, hi, dim));
}
}  // namespace

PetscErrorCode Halo::Build(const ParticleStore &store, PetscInt nown, const PetscReal *x, PetscInt stride, PetscReal width) {
  PetscFunctionBegin;
  PetscCall(Build(store, nown, x, stride, nullptr, width));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::Build(const ParticleStore &store, PetscInt nown, const PetscReal *x, PetscInt stride, const PetscReal *reach,
                           PetscReal rwide) {
  PetscFunctionBegin;
  PetscCall(Reset());
  nown_ = nown;
  const Domain &dom = store.Dom();
  const int dim = (int)dom.dim;
  const PetscMPIInt size = store.Size(), me = store.Rank();
  MPI_Comm comm = PetscObjectComm((PetscObject)store.swarm);
  auto reach_of = [&](PetscInt p) { return reach ? reach[p] : rwide; };
  std::vector<std::array<PetscReal, 3>> blo(size), bhi(size);
  PetscReal ulo[3] = {PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL}, uhi[3] = {-PETSC_MAX_REAL, -PETSC_MAX_REAL, -PETSC_MAX_REAL};
  for (PetscMPIInt r = 0; r < size; ++r) {
    store.RankBox(r, blo[r].data(), bhi[r].data());
    for (int d = 0; d < 3; ++d) ulo[d] = std::min(ulo[d], blo[r][d]), uhi[d] = std::max(uhi[d], bhi[r][d]);
  }
  const PetscReal *mylo = blo[me].data(), *myhi = bhi[me].data();
  // Distance of an owned particle to the faces of this rank's block: a particle deeper than its
  // reach (and than every wide particle's) has no image near any other block.
  auto inner = [&](const PetscReal *xp) {
    PetscReal in = PETSC_MAX_REAL;
    for (int d = 0; d < dim; ++d) in = std::min(in, std::min(xp[d] - mylo[d], myhi[d] - xp[d]));
    return in;
  };
  // The wide particles of every rank (reach above rwide and reaching out of their block): their
  // positions and reaches, gathered everywhere (a few per cent of the particles at most). A
  // uniform width (no reaches) has none.
  std::vector<PetscReal> mine;  // this rank's wide particles (x, y, z, reach)
  PetscReal width = rwide;
  std::vector<PetscMPIInt> wcount(size, 0), wdisp(size + 1, 0);
  if (reach) {
    for (PetscInt p = 0; p < nown; ++p) {
      const PetscReal *xp = x + p * stride, rp = reach[p];
      width = std::max(width, rp);
      if (rp > rwide && inner(xp) < rp) mine.insert(mine.end(), {xp[0], xp[1], xp[2], rp});
    }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &width, 1, MPIU_REAL, MPI_MAX, comm));
    const PetscMPIInt nw_me = (PetscMPIInt)mine.size();
    PetscCallMPI(MPI_Allgather(&nw_me, 1, MPI_INT, wcount.data(), 1, MPI_INT, comm));
  }
  width_ = width;
  const PetscMPIInt nw_me = (PetscMPIInt)mine.size();
  for (PetscMPIInt r = 0; r < size; ++r) wdisp[r + 1] = wdisp[r] + wcount[r];
  std::vector<PetscReal> wall(std::max<PetscMPIInt>(wdisp[size], 1));
  if (wdisp[size] > 0)
    PetscCallMPI(MPI_Allgatherv(mine.data(), nw_me, MPIU_REAL, wall.data(), wcount.data(), wdisp.data(), MPIU_REAL, comm));
  const PetscInt nwide = wdisp[size] / 4;
  nwide_ = nwide;
  // The largest reach and the bounding box (grown by that reach) of each rank's wide particles, and
  // their bins: boxes of side at least the largest wide reach (the 3^dim around a point then hold
  // every wide particle that can reach it), at most 64 per axis, over the blocks' union grown by it.
  std::vector<PetscReal> wmax_r(size, 0);
  std::vector<std::array<PetscReal, 6>> wbox(size, {{PETSC_MAX_REAL, PETSC_MAX_REAL, PETSC_MAX_REAL, -PETSC_MAX_REAL, -PETSC_MAX_REAL, -PETSC_MAX_REAL}});
  std::vector<PetscMPIInt> wrank(nwide);
  for (PetscMPIInt r = 0; r < size; ++r)
    for (PetscInt q = wdisp[r] / 4; q < wdisp[r + 1] / 4; ++q) {
      const PetscReal *w = &wall[4 * q];
      wrank[q] = r;
      wmax_r[r] = std::max(wmax_r[r], w[3]);
      for (int d = 0; d < 3; ++d) wbox[r][d] = std::min(wbox[r][d], w[d] - w[3]), wbox[r][3 + d] = std::max(wbox[r][3 + d], w[d] + w[3]);
    }
  PetscReal wmax = 0;
  for (PetscMPIInt r = 0; r < size; ++r) wmax = std::max(wmax, wmax_r[r]);
  PetscInt nb[3] = {1, 1, 1};
  PetscReal b0[3] = {0, 0, 0}, bs[3] = {1, 1, 1};
  for (int d = 0; d < dim && nwide; ++d) {
    b0[d] = ulo[d] - 2 * wmax;
    const PetscReal ext = uhi[d] - ulo[d] + 4 * wmax;
    nb[d] = std::max<PetscInt>(1, std::min<PetscInt>(64, (PetscInt)(ext / wmax)));
    bs[d] = ext / (PetscReal)nb[d];
  }
  auto bin_of = [&](const PetscReal *y, int d) {  // clamped: images far outside share the end bins
    const PetscInt k = (PetscInt)std::floor((y[d] - b0[d]) / bs[d]);
    return std::min(std::max<PetscInt>(k, 0), nb[d] - 1);
  };
  auto key = [&](PetscInt i, PetscInt j, PetscInt k) { return (k * nb[1] + j) * nb[0] + i; };
  std::vector<PetscInt> wstart(nwide ? nb[0] * nb[1] * nb[2] + 1 : 1, 0), witem(nwide), wkey(nwide);
  for (PetscInt q = 0; q < nwide; ++q) {
    const PetscReal *w = &wall[4 * q];
    wkey[q] = key(bin_of(w, 0), dim > 1 ? bin_of(w, 1) : 0, dim > 2 ? bin_of(w, 2) : 0);
    ++wstart[wkey[q] + 1];
  }
  for (size_t c = 1; c < wstart.size(); ++c) wstart[c] += wstart[c - 1];
  {
    std::vector<PetscInt> fill(wstart.begin(), wstart.end() - 1);
    for (PetscInt q = 0; q < nwide; ++q) witem[fill[wkey[q]]++] = q;
  }
  // hit[r]: some wide particle of rank r reaches the point y
  std::vector<char> hit(size, 0);
  auto wide_hits = [&](const PetscReal y[3]) {
    std::fill(hit.begin(), hit.end(), 0);
    PetscInt c[3] = {0, 0, 0};
    for (int d = 0; d < dim; ++d) c[d] = bin_of(y, d);
    const PetscInt r1 = dim > 1 ? 1 : 0, r2 = dim > 2 ? 1 : 0;
    for (PetscInt k = std::max<PetscInt>(c[2] - r2, 0); k <= std::min(c[2] + r2, nb[2] - 1); ++k)
      for (PetscInt j = std::max<PetscInt>(c[1] - r1, 0); j <= std::min(c[1] + r1, nb[1] - 1); ++j)
        for (PetscInt i = std::max<PetscInt>(c[0] - 1, 0); i <= std::min(c[0] + 1, nb[0] - 1); ++i) {
          const PetscInt kk = key(i, j, k);
          for (PetscInt e = wstart[kk]; e < wstart[kk + 1]; ++e) {
            const PetscReal *w = &wall[4 * witem[e]];
            PetscReal d2 = 0;
            for (int d = 0; d < dim; ++d) d2 += (y[d] - w[d]) * (y[d] - w[d]);
            if (d2 < w[3] * w[3]) hit[wrank[witem[e]]] = 1;
          }
        }
  };
  auto in_wbox = [&](const PetscReal y[3], PetscMPIInt r) {
    for (int d = 0; d < dim; ++d)
      if (y[d] <= wbox[r][d] || y[d] >= wbox[r][3 + d]) return false;
    return true;
  };
  // Periodic image range per axis (several images when width exceeds the box length).
  int nimg[3] = {0, 0, 0};
  for (int d = 0; d < dim; ++d)
    if (dom.periodic[d]) nimg[d] = (int)std::ceil(width / dom.L(d));
  for (int d = 0; d < dim; ++d)  // the image code below packs shifts of -8..8 per axis
    PetscCheck(nimg[d] <= 8, PetscObjectComm((PetscObject)store.swarm), PETSC_ERR_SUP,
               "Halo width %g is more than 8 periodic lengths of axis %d (%g): the box is too thin for the smoothing lengths", (double)width, d,
               (double)dom.L(d));
  // Records to send: per destination rank, pairs (local index, packed image code).
  std::vector<std::vector<PetscInt>> send(size);
  for (PetscInt p = 0; p < nown; ++p) {
    const PetscReal *xp = x + p * stride, rp = reach_of(p);
    if (inner(xp) > std::max(rp, wmax)) continue;
    // The image shifts along each axis: 0, and those whose image lies within `width` of the union
    // of the blocks along that axis (mostly none or one, instead of all 2 nimg of them).
    int shifts[3][17], nsh[3] = {1, 1, 1};
    for (int d = 0; d < 3; ++d) shifts[d][0] = 0;
    for (int d = 0; d < dim; ++d) {
      nsh[d] = 0;
      for (int s = -nimg[d]; s <= nimg[d]; ++s) {
        const PetscReal y = xp[d] + s * dom.L(d);
        if (s == 0 || (y > ulo[d] - width && y < uhi[d] + width)) shifts[d][nsh[d]++] = s;
      }
    }
    for (int a = 0; a < nsh[0]; ++a)
      for (int b = 0; b < nsh[1]; ++b)
        for (int c = 0; c < nsh[2]; ++c) {
          const int i = shifts[0][a], j = shifts[1][b], k = shifts[2][c];
          const int ijk[3] = {i, j, k};
          PetscReal y[3] = {0, 0, 0};
          for (int d = 0; d < 3; ++d) y[d] = xp[d] + (d < dim ? ijk[d] * dom.L(d) : 0.0);
          const bool self_image = (i == 0 && j == 0 && k == 0);
          bool looked = false;
          for (PetscMPIInt r = 0; r < size; ++r) {
            if (self_image && r == me) continue;
            const PetscReal dist = BoxDistance(y, blo[r].data(), bhi[r].data(), dim);
            bool need = dist < rp;
            if (!need && dist < wmax_r[r] && in_wbox(y, r)) {
              if (!looked) wide_hits(y), looked = true;
              need = hit[r] != 0;
            }
            if (need) {
              const PetscInt code = (i + 8) + 17 * ((j + 8) + 17 * (k + 8));
              send[r].push_back(p);
              send[r].push_back(code);
            }
          }
        }
  }
  std::vector<PetscMPIInt> scount(size), rcount(size), sdisp(size + 1, 0), rdisp(size + 1, 0);
  for (PetscMPIInt r = 0; r < size; ++r) scount[r] = (PetscMPIInt)send[r].size();
  PetscCallMPI(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm));
  for (PetscMPIInt r = 0; r < size; ++r) {
    sdisp[r + 1] = sdisp[r] + scount[r];
    rdisp[r + 1] = rdisp[r] + rcount[r];
  }
  std::vector<PetscInt> sbuf(sdisp[size]), rbuf(rdisp[size]);
  for (PetscMPIInt r = 0; r < size; ++r) std::copy(send[r].begin(), send[r].end(), sbuf.begin() + sdisp[r]);
  PetscCallMPI(MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPIU_INT, rbuf.data(), rcount.data(), rdisp.data(),
                             MPIU_INT, comm));
  nghost_ = rdisp[size] / 2;
  PetscSFNode *remote;
  PetscInt *ilocal;
  PetscCall(PetscMalloc1(nghost_, &remote));
  PetscCall(PetscMalloc1(nghost_, &ilocal));
  shift_.resize(nghost_);
  PetscInt g = 0;
  for (PetscMPIInt r = 0; r < size; ++r)
    for (PetscMPIInt q = rdisp[r]; q < rdisp[r + 1]; q += 2, ++g) {
      remote[g].rank = r;
      remote[g].index = rbuf[q];
      ilocal[g] = nown + g;
      const PetscInt code = rbuf[q + 1];
      const int ijk[3] = {(int)(code % 17) - 8, (int)((code / 17) % 17) - 8, (int)(code / 289) - 8};
      for (int d = 0; d < 3; ++d) shift_[g][d] = (d < dim) ? ijk[d] * dom.L(d) : 0.0;
    }
  PetscCall(PetscSFCreate(comm, &sf_));
  PetscCall(PetscSFSetGraph(sf_, nown, nghost_, ilocal, PETSC_OWN_POINTER, remote, PETSC_OWN_POINTER));
  PetscCall(PetscSFSetUp(sf_));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::Select(const std::vector<PetscInt> &ghosts) {
  PetscFunctionBegin;
  PetscCall(SelectAll());
  sel_ = ghosts;
  std::sort(sel_.begin(), sel_.end());
  sel_.erase(std::unique(sel_.begin(), sel_.end()), sel_.end());
  PetscCall(PetscSFCreateEmbeddedLeafSF(sf_, (PetscInt)sel_.size(), sel_.data(), &sub_));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::SelectAll() {
  PetscFunctionBegin;
  if (sub_) PetscCall(PetscSFDestroy(&sub_));
  sel_.clear();
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::BcastBegin(PetscInt k, PetscReal *local) const {
  PetscFunctionBegin;
  MPI_Datatype unit;
  PetscCall(Unit(k, &unit));
  PetscCall(PetscSFBcastBegin(Sf(), unit, local, local, MPI_REPLACE));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::BcastEnd(PetscInt k, PetscReal *local) const {
  PetscFunctionBegin;
  MPI_Datatype unit;
  PetscCall(Unit(k, &unit));
  PetscCall(PetscSFBcastEnd(Sf(), unit, local, local, MPI_REPLACE));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::Bcast(PetscInt k, PetscReal *local, PetscInt shift_offset) const {
  PetscFunctionBegin;
  PetscCall(BcastBegin(k, local));
  PetscCall(BcastEnd(k, local));
  if (shift_offset >= 0) {
    auto shift = [&](PetscInt g) {
      PetscReal *y = local + (nown_ + g) * k + shift_offset;
      for (int d = 0; d < 3; ++d) y[d] += shift_[g][d];
    };
    if (sub_)
      for (PetscInt g : sel_) shift(g);
    else
      for (PetscInt g = 0; g < nghost_; ++g) shift(g);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::BcastColumns(PetscInt k, PetscInt c0, PetscInt nc, PetscReal *local, PetscInt shift_offset) const {
  PetscFunctionBegin;
  PetscCheck(!sub_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Halo::BcastColumns takes every ghost (SelectAll first)");
  const PetscInt nloc = nown_ + nghost_;
  std::vector<PetscReal> &cols = cols_;
  ResizeTight(cols, (size_t)nloc * nc);
  for (PetscInt p = 0; p < nown_; ++p)
    for (PetscInt c = 0; c < nc; ++c) cols[p * nc + c] = local[p * k + c0 + c];
  PetscCall(Bcast(nc, cols.data(), shift_offset));
  for (PetscInt p = nown_; p < nloc; ++p)
    for (PetscInt c = 0; c < nc; ++c) local[p * k + c0 + c] = cols[p * nc + c];
  PetscFunctionReturn(0);
}

// The ghosts' entries of local into their owners' by op (leaf: a copy of the ghosts' entries, as
// PetscSF reduces from leaves that are not its roots' array; it reads only the ghost slots).
template <class T>
PetscErrorCode Halo::ReduceGhosts(T *local, std::vector<T> &leaf, MPI_Datatype type, MPI_Op op) const {
  PetscFunctionBegin;
  ResizeTight(leaf, (size_t)(nown_ + nghost_));
  std::copy(local + nown_, local + nown_ + nghost_, leaf.begin() + nown_);
  PetscCall(PetscSFReduceBegin(Sf(), type, leaf.data(), local, op));
  PetscCall(PetscSFReduceEnd(Sf(), type, leaf.data(), local, op));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::ReduceMax(PetscInt *local) const {
  PetscFunctionBegin;
  PetscCall(ReduceGhosts(local, leaf_, MPIU_INT, MPI_MAX));
  PetscFunctionReturn(0);
}

PetscErrorCode Halo::ReduceSum(PetscReal *local) const {
  PetscFunctionBegin;
  PetscCall(ReduceGhosts(local, leafr_, MPIU_REAL, MPI_SUM));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
