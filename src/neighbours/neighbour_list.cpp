#include "neighbours/neighbour_list.hpp"

#include <algorithm>
#include <cmath>

namespace spmhd {

PetscErrorCode NeighbourList::Build(int dim, PetscInt nown, PetscInt nloc, const PetscReal *x, PetscInt stride,
                                    const PetscReal *h, PetscReal radius, const PetscReal origin[3],
                                    const PetscReal dacell[3]) {
  PetscFunctionBegin;
  hbuild_.assign(h, h + nloc);
  dim_ = dim;
  shrink_ = 0;
  xbuild_.resize(3 * (size_t)nloc);
  for (PetscInt p = 0; p < nloc; ++p)
    for (int d = 0; d < 3; ++d) xbuild_[3 * p + d] = x[p * stride + d];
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
  // Bins sized by a typical h rather than the largest: h_ref = the median h (at least hmax/3, which
  // bounds the search extent), bins of radius * h_ref / kSub aligned with the DMDA grid
  // (quarter-cell lattice). Each particle searches the bins within radius * hmax but skips a bin
  // whose box lies farther than radius * max(h_i, max h in the bin): exact for the pair criterion
  // r < radius * max(h_i, h_j), and cheap where h varies (shocks, voids).
  hsort_.assign(h, h + nloc);
  std::nth_element(hsort_.begin(), hsort_.begin() + nloc / 2, hsort_.end());
  const PetscReal href = nloc ? std::max(hsort_[nloc / 2], hmax / 3) : hmax;
  const PetscReal reachlen = std::max(radius * href, PETSC_SMALL);
  PetscReal bin[3] = {1, 1, 1}, blo[3] = {0, 0, 0};
  PetscInt nc[3] = {1, 1, 1};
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
  // Counting sort of particles into cells, and the largest h of each cell.
  std::vector<PetscInt> &pc = bin_of_;
  pc.resize(nloc);
  cell_start_.assign(ncell + 1, 0);
  cell_hmax_.assign(ncell, 0.0);
  for (PetscInt p = 0; p < nloc; ++p) {
    PetscInt c[3];
    cell_of(x + p * stride, c);
    pc[p] = c[0] + nc[0] * (c[1] + nc[1] * c[2]);
    cell_start_[pc[p] + 1]++;
    cell_hmax_[pc[p]] = std::max(cell_hmax_[pc[p]], h[p]);
  }
  for (PetscInt c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(nloc);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (PetscInt p = 0; p < nloc; ++p) cell_items_[fill_[pc[p]]++] = p;
  // Positions and h in bin order: the candidate loops below read contiguous memory.
  xbin_.resize(3 * (size_t)nloc);
  hbin_.resize(nloc);
  for (PetscInt q = 0; q < nloc; ++q) {
    const PetscInt j = cell_items_[q];
    for (int d = 0; d < 3; ++d) xbin_[3 * q + d] = x[j * stride + d];
    hbin_[q] = h[j];
  }
  // The search goes bin by bin: the particles of the bins within reach of bin B (the gap between
  // the two bins below radius * max(h) of either) are gathered once into contiguous arrays, and
  // every owned particle of B scans them with a branch-free append.
  PetscInt reach[3] = {0, 0, 0};
  for (int d = 0; d < dim; ++d) reach[d] = (PetscInt)std::ceil(radius * hmax * inv[d] * (1 - 1e-12));
  begin_.assign(nown, 0);
  end_.assign(nown, 0);
  if (nbr_.size() < (size_t)nown * (dim == 3 ? 100 : dim == 2 ? 30 : 8)) nbr_.resize((size_t)nown * (dim == 3 ? 100 : dim == 2 ? 30 : 8));
  size_t npairs = 0;
  const PetscReal r2fac = radius * radius;
  // Squared gap along one axis between two bins dc apart.
  auto gap2 = [](PetscInt dc, PetscReal w) {
    const PetscReal g = (dc < 0 ? -dc : dc) > 1 ? ((dc < 0 ? -dc : dc) - 1) * w : 0.0;
    return g * g;
  };
  for (PetscInt cc = 0; cc < ncell; ++cc) {
    PetscInt nmine = 0;
    for (PetscInt q = cell_start_[cc]; q < cell_start_[cc + 1]; ++q) nmine += cell_items_[q] < nown;
    if (!nmine) continue;
    const PetscInt c[3] = {cc % nc[0], (cc / nc[0]) % nc[1], cc / (nc[0] * nc[1])};
    const PetscReal hB = cell_hmax_[cc];
    cand_x_.clear();
    cand_y_.clear();
    cand_z_.clear();
    cand_h_.clear();
    cand_i_.clear();
    for (PetscInt cz = std::max<PetscInt>(0, c[2] - reach[2]); cz <= std::min<PetscInt>(nc[2] - 1, c[2] + reach[2]); ++cz) {
      const PetscReal gz = dim > 2 ? gap2(cz - c[2], bin[2]) : 0.0;
      for (PetscInt cy = std::max<PetscInt>(0, c[1] - reach[1]); cy <= std::min<PetscInt>(nc[1] - 1, c[1] + reach[1]); ++cy) {
        const PetscReal gyz = gz + (dim > 1 ? gap2(cy - c[1], bin[1]) : 0.0);
        for (PetscInt cx = std::max<PetscInt>(0, c[0] - reach[0]); cx <= std::min<PetscInt>(nc[0] - 1, c[0] + reach[0]); ++cx) {
          const PetscInt c2 = cx + nc[0] * (cy + nc[1] * cz);
          const PetscReal hb = std::max(hB, cell_hmax_[c2]);
          if (gyz + gap2(cx - c[0], bin[0]) >= r2fac * hb * hb) continue;
          for (PetscInt q = cell_start_[c2]; q < cell_start_[c2 + 1]; ++q) {
            cand_x_.push_back(xbin_[3 * q]);
            cand_y_.push_back(dim > 1 ? xbin_[3 * q + 1] : 0.0);
            cand_z_.push_back(dim > 2 ? xbin_[3 * q + 2] : 0.0);
            cand_h_.push_back(r2fac * hbin_[q] * hbin_[q]);  // the squared reach of j
            cand_i_.push_back(cell_items_[q]);
          }
        }
      }
    }
    const PetscInt ncand = (PetscInt)cand_i_.size();
    cand_m_.resize(ncand);
    const PetscReal *X = cand_x_.data(), *Y = cand_y_.data(), *Z = cand_z_.data(), *H = cand_h_.data();
    const PetscInt *I = cand_i_.data();
    for (PetscInt q0 = cell_start_[cc]; q0 < cell_start_[cc + 1]; ++q0) {
      const PetscInt i = cell_items_[q0];
      if (i >= nown) continue;
      if (nbr_.size() < npairs + (size_t)ncand) nbr_.resize(std::max(nbr_.size() + nbr_.size() / 2, npairs + (size_t)ncand));
      PetscInt *out = nbr_.data() + npairs;
      const PetscReal xi = xbin_[3 * q0], yi = dim > 1 ? xbin_[3 * q0 + 1] : 0.0, zi = dim > 2 ? xbin_[3 * q0 + 2] : 0.0, hi_ = h[i];
      // Two loops: the distance test over the contiguous candidates (which the compiler vectorises;
      // the inactive axes are gathered as 0) into a mask, then the append of the masked ones.
      const PetscReal thr_i = r2fac * hi_ * hi_;
      PetscInt *M = cand_m_.data();
      for (PetscInt q = 0; q < ncand; ++q) {
        const PetscReal ex = xi - X[q], ey = yi - Y[q], ez = zi - Z[q];
        M[q] = ex * ex + ey * ey + ez * ez < std::max(thr_i, H[q]);
      }
      PetscInt n = 0;
      for (PetscInt q = 0; q < ncand; ++q) {
        out[n] = I[q];
        n += M[q] & (I[q] != i);
      }
      begin_[i] = (PetscInt)npairs;
      end_[i] = (PetscInt)(npairs + n);
      npairs += n;
    }
  }
  npairs_ = (PetscInt)npairs;  // nbr_ keeps its size: the next build reuses the memory
  PetscFunctionReturn(0);
}

bool NeighbourList::Track(PetscInt nloc, const PetscReal *x, PetscInt stride, PetscReal kernel_radius) {
  if ((size_t)nloc != hbuild_.size()) return false;
  PetscReal d2max = 0;
  for (PetscInt p = 0; p < nloc; ++p) {
    PetscReal d2 = 0;
    for (int d = 0; d < dim_; ++d) {
      const PetscReal e = x[p * stride + d] - xbuild_[3 * p + d];
      d2 += e * e;
    }
    d2max = std::max(d2max, d2);
  }
  shrink_ = 2 * std::sqrt(d2max) / kernel_radius;
  return true;
}

}  // namespace spmhd
