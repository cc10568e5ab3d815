#include "neighbours/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "core/tight.hpp"

namespace spmhd {

namespace {

// out[0..n) = the ids[k] with mask[k] != 0 and ids[k] != self, in order; returns n. With AVX-512,
// 16 candidates at a time are compressed in a register and stored whole (entries n..n+15, all
// below len since n <= k: out needs room for len entries, as without it).
inline PetscInt AppendMasked(const PetscInt *ids, const PetscInt *mask, PetscInt len, PetscInt self, PetscInt *out) {
  PetscInt n = 0, k = 0;
#if defined(__AVX512F__)
  if constexpr (sizeof(PetscInt) == 4) {
    const __m512i vself = _mm512_set1_epi32(self);
    for (; k + 16 <= len; k += 16) {
      const __m512i id = _mm512_loadu_si512(ids + k), mk = _mm512_loadu_si512(mask + k);
      const __mmask16 keep = _mm512_test_epi32_mask(mk, mk) & _mm512_cmpneq_epi32_mask(id, vself);
      _mm512_storeu_si512(out + n, _mm512_maskz_compress_epi32(keep, id));
      n += __builtin_popcount((unsigned)keep);
    }
  }
#endif
  for (; k < len; ++k) {  // written always, counted only when kept: no branch
    out[n] = ids[k];
    n += mask[k] & (ids[k] != self);
  }
  return n;
}

}  // namespace

PetscErrorCode NeighbourList::Build(int dim, PetscInt nown, PetscInt nloc, const PetscReal *x, PetscInt stride,
                                    const PetscReal *h, PetscReal radius, const PetscReal origin[3],
                                    const PetscReal dacell[3], PetscReal pairs_hint) {
  PetscFunctionBegin;
  ResizeDiscard(hbuild_, nloc);
  std::copy_n(h, nloc, hbuild_.begin());
  dim_ = dim;
  shrink_ = 0;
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
  // (hbin_ serves as the scratch copy of h here; it gets the bins' reaches below.)
  ResizeDiscard(hbin_, nloc);
  std::copy_n(h, nloc, hbin_.begin());
  std::nth_element(hbin_.begin(), hbin_.begin() + nloc / 2, hbin_.end());
  const PetscReal href = nloc ? std::max(hbin_[nloc / 2], hmax / 3) : hmax;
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
  ResizeDiscard(pc, nloc);
  AssignTight(cell_start_, ncell + 1, (PetscInt)0);
  AssignTight(cell_hmax_, ncell, (PetscReal)0);
  for (PetscInt p = 0; p < nloc; ++p) {
    PetscInt c[3];
    cell_of(x + p * stride, c);
    pc[p] = c[0] + nc[0] * (c[1] + nc[1] * c[2]);
    cell_start_[pc[p] + 1]++;
    cell_hmax_[pc[p]] = std::max(cell_hmax_[pc[p]], h[p]);
  }
  for (PetscInt c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  ResizeDiscard(cell_items_, nloc);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (PetscInt p = 0; p < nloc; ++p) cell_items_[fill_[pc[p]]++] = p;
  // Positions (0 on inactive axes) and squared reaches radius^2 h^2 in bin order, one array each:
  // the candidate loops below read them contiguously.
  const PetscReal r2fac = radius * radius;
  ResizeDiscard(xbin_, 3 * (size_t)nloc);
  for (PetscInt q = 0; q < nloc; ++q) {
    const PetscInt j = cell_items_[q];
    for (int d = 0; d < 3; ++d) xbin_[d * (size_t)nloc + q] = d < dim ? x[j * stride + d] : 0.0;
    hbin_[q] = r2fac * h[j] * h[j];
  }
  const PetscReal *X = xbin_.data(), *Y = X + nloc, *Z = Y + nloc, *H2 = hbin_.data();
  const PetscInt *I = cell_items_.data();
  // The search goes bin by bin. The bins within reach of bin B (the gap between the two below
  // radius * max(h) of either) form, row by row along x, contiguous runs of particles, gathered into
  // B's candidate arrays; every owned particle of B tests them into a mask, then appends the masked ones.
  PetscInt reach[3] = {0, 0, 0};
  for (int d = 0; d < dim; ++d) reach[d] = (PetscInt)std::ceil(radius * hmax * inv[d] * (1 - 1e-12));
  AssignTight(begin_, nown, (PetscInt)0);
  AssignTight(end_, nown, (PetscInt)0);
  // nbr_ keeps its size from the last build, or starts at 15% over the expected pairs; where that
  // is short it grows to the pairs so far plus, for the owned particles still to come, 5% more than
  // the mean so far.
  if (nbr_.size() < (size_t)(nown * pairs_hint)) ResizeDiscard(nbr_, (size_t)(1.15 * nown * pairs_hint));
  size_t npairs = 0, ncand_max = 0;
  PetscInt ndone = 0;
  // Squared gap along one axis between two bins dc apart.
  auto gap2 = [](PetscInt dc, PetscReal w) {
    const PetscReal g = (dc < 0 ? -dc : dc) > 1 ? ((dc < 0 ? -dc : dc) - 1) * w : 0.0;
    return g * g;
  };
  for (PetscInt cc = 0; cc < ncell; ++cc) {
    PetscInt nmine = 0;
    for (PetscInt q = cell_start_[cc]; q < cell_start_[cc + 1]; ++q) nmine += I[q] < nown;
    if (!nmine) continue;
    const PetscInt c[3] = {cc % nc[0], (cc / nc[0]) % nc[1], cc / (nc[0] * nc[1])};
    const PetscReal hB = cell_hmax_[cc];
    runs_.clear();
    PetscInt ncand = 0;
    for (PetscInt cz = std::max<PetscInt>(0, c[2] - reach[2]); cz <= std::min<PetscInt>(nc[2] - 1, c[2] + reach[2]); ++cz) {
      const PetscReal gz = dim > 2 ? gap2(cz - c[2], bin[2]) : 0.0;
      for (PetscInt cy = std::max<PetscInt>(0, c[1] - reach[1]); cy <= std::min<PetscInt>(nc[1] - 1, c[1] + reach[1]); ++cy) {
        const PetscReal gyz = gz + (dim > 1 ? gap2(cy - c[1], bin[1]) : 0.0);
        const PetscInt row = nc[0] * (cy + nc[1] * cz);
        auto in_reach = [&](PetscInt cx) {
          const PetscReal hb = std::max(hB, cell_hmax_[row + cx]);
          return gyz + gap2(cx - c[0], bin[0]) < r2fac * hb * hb;
        };
        // The run from the first to the last bin of the row within reach (bins between them that
        // are not only cost a distance test each).
        PetscInt lo = std::max<PetscInt>(0, c[0] - reach[0]), hi = std::min<PetscInt>(nc[0] - 1, c[0] + reach[0]);
        while (lo <= hi && !in_reach(lo)) ++lo;
        while (hi >= lo && !in_reach(hi)) --hi;
        if (lo > hi) continue;
        const PetscInt q0 = cell_start_[row + lo], q1 = cell_start_[row + hi + 1];
        if (q1 > q0) {
          runs_.push_back(q0);
          runs_.push_back(q1);
          ncand += q1 - q0;
        }
      }
    }
    // The candidates of the bin, gathered once (ids, positions, reaches^2) into contiguous arrays:
    // each owned particle of the bin then tests them in one vectorised loop into a mask and
    // appends the masked ones (the runs alone, a dozen particles each, are too short for that).
    ResizeTight(cand_m_, ncand);
    ResizeTight(cand_id_, ncand);
    ResizeTight(cand_x_, 4 * (size_t)ncand);
    ncand_max = std::max(ncand_max, (size_t)ncand);
    PetscInt *M = cand_m_.data(), *CI = cand_id_.data();
    PetscReal *CX = cand_x_.data(), *CY = CX + ncand, *CZ = CY + ncand, *CH2 = CZ + ncand;
    {
      PetscInt m = 0;
      for (size_t r = 0; r < runs_.size(); r += 2)
        for (PetscInt q = runs_[r]; q < runs_[r + 1]; ++q, ++m) CI[m] = I[q], CX[m] = X[q], CY[m] = Y[q], CZ[m] = Z[q], CH2[m] = H2[q];
    }
    for (PetscInt qi = cell_start_[cc]; qi < cell_start_[cc + 1]; ++qi) {
      const PetscInt i = I[qi];
      if (i >= nown) continue;
      if (nbr_.size() < npairs + (size_t)ncand) {
        const double mean = ndone ? (double)npairs / ndone : (double)ncand;
        ResizeTight(nbr_, npairs + (size_t)ncand + (size_t)(1.05 * mean * (nown - ndone)));
      }
      ++ndone;
      PetscInt *out = nbr_.data() + npairs;
      const PetscReal xi = X[qi], yi = Y[qi], zi = Z[qi], thr_i = H2[qi];
#pragma omp simd
      for (PetscInt m = 0; m < ncand; ++m) {
        const PetscReal ex = xi - CX[m], ey = yi - CY[m], ez = zi - CZ[m];
        M[m] = ex * ex + ey * ey + ez * ez < std::max(thr_i, CH2[m]);
      }
      const PetscInt n = AppendMasked(CI, M, ncand, i, out);
      begin_[i] = (PetscInt)npairs;
      end_[i] = (PetscInt)(npairs + n);
      npairs += n;
    }
  }
  npairs_ = (PetscInt)npairs;
  // The next build reuses the memory; a list that came out at two thirds of it or less (a halo that
  // narrowed, an estimate far off) gives the surplus back.
  if (nbr_.size() > (npairs + ncand_max) * 3 / 2 + 1024) {
    std::vector<PetscInt> tight;
    tight.reserve(npairs + npairs / 10 + ncand_max);
    tight.assign(nbr_.begin(), nbr_.begin() + npairs);
    tight.resize(tight.capacity());
    nbr_.swap(tight);
  }
  PetscFunctionReturn(0);
}

bool NeighbourList::Track(PetscInt nloc, const PetscReal *x, PetscInt stride, PetscReal kernel_radius) {
  if ((size_t)nloc != hbuild_.size()) return false;
  PetscReal d2max = 0;
  // The positions at the build are xbin_, in bin order (particle cell_items_[q] at slot q).
  for (PetscInt q = 0; q < nloc; ++q) {
    const PetscInt p = cell_items_[q];
    PetscReal d2 = 0;
    for (int d = 0; d < dim_; ++d) {
      const PetscReal e = x[p * stride + d] - xbin_[d * (size_t)nloc + q];
      d2 += e * e;
    }
    d2max = std::max(d2max, d2);
  }
  shrink_ = 2 * std::sqrt(d2max) / kernel_radius;
  return true;
}

}  // namespace spmhd
