#include "neighbours/neighbour_list.hpp"

#include <algorithm>
#include <cmath>

namespace spmhd {

PetscErrorCode NeighbourList::Build(int dim, PetscInt nown, PetscInt nloc, const PetscReal *x, PetscInt stride,
                                    const PetscReal *h, PetscReal radius, const PetscReal origin[3],
                                    const PetscReal dacell[3]) {
  PetscFunctionBegin;
  hbuild_.assign(h, h + nloc);
  PetscReal lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, hmax = 0;
  for (int d = 0; d < dim; ++d) {
    lo[d] = PETSC_MAX_REAL;
    hi[d] = -PETSC_MAX_REAL;
  }
  for (PetscInt p = 0; p < nloc; ++p) {
    for (int d = 0; d < dim; ++d) {
      lo[d] = std::min(lo[d], x[p * stride + d]);
      hi[d] = std::max(hi[d], x[p * stride + d]);
    }
    hmax = std::max(hmax, h[p]);
  }
  // Bins: k DMDA cells per axis, k a multiple of 1/4 with k * cell >= radius * hmax / kSub, aligned
  // with the DMDA grid (quarter-cell lattice), so every listed pair lies within kSub bins.
  const PetscReal reachlen = std::max(radius * hmax, PETSC_SMALL);
  PetscReal bin[3] = {1, 1, 1}, blo[3] = {0, 0, 0};
  PetscInt nc[3] = {1, 1, 1};
  // Bins of half the reach, searched +-2 deep: 42% fewer candidate pairs than reach-sized bins in 3D.
  constexpr int kSub = 2;
  for (int d = 0; d < dim; ++d) bin[d] = 0.25 * dacell[d] * std::ceil(4.0 * reachlen / (kSub * dacell[d]) * (1 - 1e-12));
  for (;;) {
    for (int d = 0; d < dim; ++d) {
      blo[d] = origin[d] + std::floor((lo[d] - origin[d]) / bin[d]) * bin[d];
      nc[d] = std::max<PetscInt>(1, (PetscInt)((hi[d] - blo[d]) / bin[d]) + 1);
    }
    // Keep the bin grid comparable to the particle count (very thin, widely spread halos).
    if ((double)nc[0] * nc[1] * nc[2] <= 8.0 * (double)nloc + 64) break;
    for (int d = 0; d < dim; ++d) bin[d] *= 2;
  }
  PetscReal inv[3] = {0, 0, 0};
  for (int d = 0; d < dim; ++d) inv[d] = 1.0 / bin[d];
  const PetscInt ncell = nc[0] * nc[1] * nc[2];
  auto cell_of = [&](const PetscReal *y, PetscInt c[3]) {
    for (int d = 0; d < 3; ++d) c[d] = 0;
    for (int d = 0; d < dim; ++d) c[d] = std::min<PetscInt>(nc[d] - 1, std::max<PetscInt>(0, (PetscInt)((y[d] - blo[d]) * inv[d])));
  };
  // Counting sort of particles into cells.
  std::vector<PetscInt> &pc = bin_of_;
  pc.resize(nloc);
  cell_start_.assign(ncell + 1, 0);
  for (PetscInt p = 0; p < nloc; ++p) {
    PetscInt c[3];
    cell_of(x + p * stride, c);
    pc[p] = c[0] + nc[0] * (c[1] + nc[1] * c[2]);
    cell_start_[pc[p] + 1]++;
  }
  for (PetscInt c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(nloc);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (PetscInt p = 0; p < nloc; ++p) cell_items_[fill_[pc[p]]++] = p;
  // Search radius per pair: radius * max(h_i, h_j); cells are large enough for hmax.
  const PetscInt reach[3] = {kSub, dim > 1 ? kSub : 0, dim > 2 ? kSub : 0};
  start_.assign(nown + 1, 0);
  nbr_.clear();
  nbr_.reserve((size_t)nown * (dim == 3 ? 80 : dim == 2 ? 30 : 8));
  const PetscReal r2fac = radius * radius;
  for (PetscInt i = 0; i < nown; ++i) {
    const PetscReal *xi = x + i * stride;
    const PetscReal hi_ = h[i];
    PetscInt c[3];
    cell_of(xi, c);
    for (PetscInt dz = -reach[2]; dz <= reach[2]; ++dz) {
      const PetscInt cz = c[2] + dz;
      if (cz < 0 || cz >= nc[2]) continue;
      for (PetscInt dy = -reach[1]; dy <= reach[1]; ++dy) {
        const PetscInt cy = c[1] + dy;
        if (cy < 0 || cy >= nc[1]) continue;
        for (PetscInt dx = -kSub; dx <= kSub; ++dx) {
          const PetscInt cx = c[0] + dx;
          if (cx < 0 || cx >= nc[0]) continue;
          const PetscInt cc = cx + nc[0] * (cy + nc[1] * cz);
          for (PetscInt q = cell_start_[cc]; q < cell_start_[cc + 1]; ++q) {
            const PetscInt j = cell_items_[q];
            if (j == i) continue;
            const PetscReal *xj = x + j * stride;
            PetscReal r2 = 0;
            for (int d = 0; d < dim; ++d) {
              const PetscReal e = xi[d] - xj[d];
              r2 += e * e;
            }
            const PetscReal hm = std::max(hi_, h[j]);
            if (r2 < r2fac * hm * hm) nbr_.push_back(j);
          }
        }
      }
    }
    start_[i + 1] = (PetscInt)nbr_.size();
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
