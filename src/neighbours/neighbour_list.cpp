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
                                    const PetscReal *hin, PetscInt hstride, PetscReal radius, const PetscReal origin[3],
                                    const PetscReal box[3], PetscReal pairs_hint) {
  PetscFunctionBegin;
  ResizeDiscard(hbuild_, nloc);
  for (PetscInt p = 0; p < nloc; ++p) hbuild_[p] = hin[p * hstride];
  const PetscReal *h = hbuild_.data();
  dim_ = dim;
  shrink_ = 0;
  if (nloc == 0) {  // no particle (a rank with no active one): an empty list, no bins
    begin_.clear(), count_.clear(), cell_items_.clear(), xbin_.clear();
    npairs_ = 0, nbytes_ = 0;
    PetscFunctionReturn(0);
  }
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
  // bounds the search extent), bins of about radius * h_ref dividing the DMDA box (the same on every
  // rank count, below). Each particle searches the bins within radius * hmax but skips a bin
  // whose box lies farther than radius * max(h_i, max h in the bin): exact for the pair criterion
  // r < radius * max(h_i, h_j), and cheap where h varies (shocks, voids).
  // The arrays used only here (h2bin, pc, fill) are freed at the end, so that they take no memory
  // while the list is used. (h2bin serves as the scratch copy of h here; it gets the reaches below.)
  std::vector<PetscReal> h2bin = TightArray<PetscReal>(nloc);
  std::copy_n(h, nloc, h2bin.begin());
  std::nth_element(h2bin.begin(), h2bin.begin() + nloc / 2, h2bin.end());
  const PetscReal href = nloc ? std::max(h2bin[nloc / 2], hmax / 3) : hmax;
  const PetscReal reachlen = std::max(radius * href, PETSC_SMALL);
  PetscReal bin[3] = {1, 1, 1}, blo[3] = {0, 0, 0};
  PetscInt nc[3] = {1, 1, 1};
  // Bins of box/nb along each axis, nb a multiple of 4 (or 2, or 1 on a short axis) with bins at
  // least as wide as the reach: the equal rank blocks of 1, 2 and 4 ranks along an axis have their
  // boundaries on bin edges, so no bin mixes owned particles with another rank's and the pairs are
  // summed in the same order on those rank counts. Half the reach (session 8) searched more rows and
  // runs per bin, each gathered for fewer particles: with about one reach per bin the builds take
  // 14% less time at 1e6 (OT slab) and half as long on the Sedov blast at 5e5 (bench/README.md,
  // session 13).
  for (int d = 0; d < dim; ++d) {
    PetscInt nb = std::max<PetscInt>(1, (PetscInt)std::floor(box[d] / reachlen * (1 + 1e-12)));
    for (PetscInt q = 4; q > 1; q /= 2)
      if (nb >= q) {
        nb = nb / q * q;
        break;
      }
    bin[d] = box[d] / (PetscReal)nb;
  }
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
  std::vector<PetscInt> pc = TightArray<PetscInt>(nloc);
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
  // The largest h of each row of bins along x (a row out of reach of a bin at that h is skipped
  // without a test per bin) and the bins that hold owned particles (the only ones searched: with
  // individual time steps, the active particles among many others).
  const PetscInt nrow = nc[1] * nc[2];
  AssignTight(row_hmax_, nrow, (PetscReal)0);
  for (PetscInt c = 0; c < ncell; ++c) row_hmax_[c / nc[0]] = std::max(row_hmax_[c / nc[0]], cell_hmax_[c]);
  AssignTight(cell_owned_, ncell, (char)0);
  for (PetscInt p = 0; p < nown; ++p) cell_owned_[pc[p]] = 1;
  ResizeDiscard(cell_items_, nloc);
  {
    std::vector<PetscInt> fill = TightArray<PetscInt>(ncell);
    std::copy_n(cell_start_.begin(), ncell, fill.begin());
    for (PetscInt p = 0; p < nloc; ++p) cell_items_[fill[pc[p]]++] = p;
  }
  // Positions (0 on inactive axes) and squared reaches radius^2 h^2 in bin order, one array each:
  // the candidate loops below read them contiguously.
  const PetscReal r2fac = radius * radius;
  ResizeDiscard(xbin_, 3 * (size_t)nloc);
  for (PetscInt q = 0; q < nloc; ++q) {
    const PetscInt j = cell_items_[q];
    for (int d = 0; d < 3; ++d) xbin_[d * (size_t)nloc + q] = d < dim ? x[j * stride + d] : 0.0;
    h2bin[q] = r2fac * h[j] * h[j];
  }
  const PetscReal *X = xbin_.data(), *Y = X + nloc, *Z = Y + nloc, *H2 = h2bin.data();
  const PetscInt *I = cell_items_.data();
  // The search goes bin by bin. The bins within reach of bin B (the gap between the two below
  // radius * max(h) of either) form, row by row along x, contiguous runs of particles, gathered into
  // B's candidate arrays; every owned particle of B tests them into a mask, then appends the masked ones.
  PetscInt reach[3] = {0, 0, 0};
  for (int d = 0; d < dim; ++d) reach[d] = (PetscInt)std::ceil(radius * hmax * inv[d] * (1 - 1e-12));
  AssignTight(begin_, nown, (std::uint32_t)0);
  AssignTight(count_, nown, (PetscInt)0);
  // code_ keeps its size from the last build, or starts at 5% more bytes per particle than the last
  // build's (the first: 1.6 bytes per expected pair), so that builds of the same particles do not
  // grow and shrink it each time; where that is short it grows to the bytes so far plus, for the
  // owned particles still to come, 5% more than the mean so far.
  const double row_bytes = nbytes_ > 0 && nown_built_ > 0 ? 1.05 * (double)nbytes_ / (double)nown_built_ : 1.6 * pairs_hint;
  if (code_.size() < (size_t)(row_bytes * nown)) PetscCall(code_.Resize((size_t)(row_bytes * nown) + PackedIds::kPad));
  size_t npairs = 0, nbytes = 0, ncand_max = 0;
  PetscInt ndone = 0;
  // Squared gap along one axis between two bins dc apart.
  auto gap2 = [](PetscInt dc, PetscReal w) {
    const PetscReal g = (dc < 0 ? -dc : dc) > 1 ? ((dc < 0 ? -dc : dc) - 1) * w : 0.0;
    return g * g;
  };
  for (PetscInt cc = 0; cc < ncell; ++cc) {
    if (!cell_owned_[cc]) continue;
    const PetscInt c[3] = {cc % nc[0], (cc / nc[0]) % nc[1], cc / (nc[0] * nc[1])};
    const PetscReal hB = cell_hmax_[cc];
    runs_.clear();
    PetscInt ncand = 0;
    for (PetscInt cz = std::max<PetscInt>(0, c[2] - reach[2]); cz <= std::min<PetscInt>(nc[2] - 1, c[2] + reach[2]); ++cz) {
      const PetscReal gz = dim > 2 ? gap2(cz - c[2], bin[2]) : 0.0;
      for (PetscInt cy = std::max<PetscInt>(0, c[1] - reach[1]); cy <= std::min<PetscInt>(nc[1] - 1, c[1] + reach[1]); ++cy) {
        const PetscReal gyz = gz + (dim > 1 ? gap2(cy - c[1], bin[1]) : 0.0);
        const PetscInt row = nc[0] * (cy + nc[1] * cz);
        // No bin of the row lies within reach at h = max(hB, the row's largest h) beyond ext bins
        // along x: (|dx| - 1) bin_x < sqrt(lim) there (worth its square root where that h is
        // well below the largest: shocks, voids; with h nearly uniform, ext = reach).
        const PetscReal hr = std::max(hB, row_hmax_[cy + nc[1] * cz]), lim = r2fac * hr * hr - gyz;
        if (lim <= 0) continue;
        const PetscInt ext = hr < 0.5 * hmax ? std::min(reach[0], (PetscInt)(std::sqrt(lim) * inv[0]) + 1) : reach[0];
        auto in_reach = [&](PetscInt cx) {
          const PetscReal hb = std::max(hB, cell_hmax_[row + cx]);
          return gyz + gap2(cx - c[0], bin[0]) < r2fac * hb * hb;
        };
        // The run from the first to the last bin of the row within reach (bins between them that
        // are not only cost a distance test each).
        PetscInt lo = std::max<PetscInt>(0, c[0] - ext), hi = std::min<PetscInt>(nc[0] - 1, c[0] + ext);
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
    ResizeTight(row_, ncand);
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
      const PetscReal xi = X[qi], yi = Y[qi], zi = Z[qi], thr_i = H2[qi];
#pragma omp simd
      for (PetscInt m = 0; m < ncand; ++m) {
        const PetscReal ex = xi - CX[m], ey = yi - CY[m], ez = zi - CZ[m];
        M[m] = ex * ex + ey * ey + ez * ez < std::max(thr_i, CH2[m]);
      }
      const PetscInt n = AppendMasked(CI, M, ncand, i, row_.data());
      if (code_.size() < nbytes + PackedIds::Bytes(n)) {
        const double mean = ndone ? (double)nbytes / ndone : 4.0 * n;
        PetscCall(code_.Resize(nbytes + PackedIds::Bytes(n) + (size_t)(1.05 * mean * (nown - ndone))));
      }
      ++ndone;
      PetscCheck(nbytes < (size_t)UINT32_MAX, PETSC_COMM_SELF, PETSC_ERR_SUP, "The neighbour list of this rank exceeds 4 GiB: use more ranks");
      begin_[i] = (std::uint32_t)nbytes;
      count_[i] = n;
      nbytes = PackedIds::Pack(row_.data(), n, i, code_.data() + nbytes) - code_.data();
      npairs += n;
    }
  }
  npairs_ = (PetscInt)npairs;
  nbytes_ = nbytes;
  nown_built_ = nown;
  // The next build reuses the memory; a list that came out more than 10% short of it (the first
  // estimate, a halo that narrowed) gives the surplus back, keeping 5%.
  if (code_.size() > nbytes + nbytes / 10 + PackedIds::Bytes(ncand_max) + 4096) PetscCall(code_.Resize(nbytes + nbytes / 20 + PackedIds::Bytes(ncand_max)));
  PetscFunctionReturn(0);
}

PetscErrorCode NeighbourList::ByteBuffer::Resize(std::size_t m) {
  PetscFunctionBegin;
  void *q = std::realloc(p, m);
  PetscCheck(q || m == 0, PETSC_COMM_SELF, PETSC_ERR_MEM, "Out of memory for the neighbour list (%zu bytes)", m);
  p = (unsigned char *)q, n = m;
  AdviseHugePages(p, n);  // the part past the old size is not touched yet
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

void ReachMask::Mark(int dim, PetscInt nloc, const PetscReal *x, PetscInt stride, const PetscReal *h, PetscInt hstride, const PetscInt *marked,
                     PetscInt nm, PetscReal hall, PetscReal radius, char *keep) {
  if (nloc == 0) return;
  if (nm == 0) {
    std::fill(keep, keep + nloc, (char)0);
    return;
  }
  // The marked particles' bounding box and their mean h: a kept particle lies within radius times
  // the largest h of a marked one, so the grid covers the box grown by it.
  PetscReal lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, hsum = 0;
  for (int d = 0; d < dim; ++d) lo[d] = PETSC_MAX_REAL, hi[d] = -PETSC_MAX_REAL;
  for (PetscInt m = 0; m < nm; ++m) {
    const PetscInt p = marked[m];
    for (int d = 0; d < dim; ++d) lo[d] = std::min(lo[d], x[p * stride + d]), hi[d] = std::max(hi[d], x[p * stride + d]);
    hsum += h[p * hstride];
  }
  const PetscReal grow = radius * hall;
  for (int d = 0; d < dim; ++d) lo[d] -= grow, hi[d] += grow;
  PetscReal w = hsum > 0 ? radius * hsum / nm : 1;
  PetscInt nc[3] = {1, 1, 1};
  for (;;) {
    for (int d = 0; d < dim; ++d) nc[d] = (PetscInt)((hi[d] - lo[d]) / w) + 1;
    if ((double)nc[0] * nc[1] * nc[2] <= (double)nloc + 64) break;
    w *= 2;
  }
  const PetscInt ncell = nc[0] * nc[1] * nc[2];
  auto cell_of = [&](const PetscReal *xp, PetscInt ci[3]) {
    for (int d = 0; d < 3; ++d) ci[d] = d < dim ? std::clamp<PetscInt>((PetscInt)((xp[d] - lo[d]) / w), 0, nc[d] - 1) : 0;
  };
  AssignTight(hmark_, ncell, (PetscReal)-1);
  for (PetscInt m = 0; m < nm; ++m) {
    const PetscInt p = marked[m];
    PetscInt ci[3];
    cell_of(x + p * stride, ci);
    PetscReal &hm = hmark_[ci[0] + nc[0] * (ci[1] + nc[1] * ci[2])];
    hm = std::max(hm, h[p * hstride]);
  }
  // sat_: the count of marked cells in [0, i) x [0, j) x [0, k), (nc + 1)^3 entries
  const PetscInt s0 = nc[0] + 1, s1 = nc[1] + 1;
  AssignTight(sat_, (size_t)s0 * s1 * (nc[2] + 1), (PetscInt)0);
  auto S = [&](PetscInt i, PetscInt j, PetscInt k) -> PetscInt & { return sat_[i + s0 * (j + s1 * k)]; };
  for (PetscInt k = 0; k < nc[2]; ++k)
    for (PetscInt j = 0; j < nc[1]; ++j)
      for (PetscInt i = 0; i < nc[0]; ++i)
        S(i + 1, j + 1, k + 1) = (hmark_[i + nc[0] * (j + nc[1] * k)] >= 0) + S(i, j + 1, k + 1) + S(i + 1, j, k + 1) + S(i + 1, j + 1, k) -
                                 S(i, j, k + 1) - S(i, j + 1, k) - S(i + 1, j, k) + S(i, j, k);
  // Two particles r apart lie at most ceil(r / w) cells apart along each axis (clamping into the
  // grid only brings them closer).
  auto span = [&](PetscReal hh, const PetscInt ci[3], PetscInt a[3], PetscInt b[3]) {
    const PetscReal r = std::ceil(radius * hh / w);
    for (int d = 0; d < 3; ++d) {
      const PetscInt rr = r < (PetscReal)nc[d] ? (PetscInt)r : nc[d];
      a[d] = std::max<PetscInt>(0, ci[d] - rr), b[d] = std::min<PetscInt>(nc[d] - 1, ci[d] + rr);
    }
  };
  AssignTight(near_, ncell, (char)0);
  for (PetscInt c = 0; c < ncell; ++c) {
    if (hmark_[c] < 0) continue;  // the cells within a marked particle's reach
    const PetscInt ci[3] = {c % nc[0], (c / nc[0]) % nc[1], c / (nc[0] * nc[1])};
    PetscInt a[3], b[3];
    span(hmark_[c], ci, a, b);
    for (PetscInt k = a[2]; k <= b[2]; ++k)
      for (PetscInt j = a[1]; j <= b[1]; ++j)
        for (PetscInt i = a[0]; i <= b[0]; ++i) near_[i + nc[0] * (j + nc[1] * k)] = 1;
  }
  // Each particle: in such a cell, or with a marked cell within its own reach.
  for (PetscInt p = 0; p < nloc; ++p) {
    const PetscReal *xp = x + p * stride;
    bool inside = true;
    for (int d = 0; d < dim; ++d) inside = inside && xp[d] >= lo[d] && xp[d] <= hi[d];
    if (!inside) {
      keep[p] = 0;
      continue;
    }
    PetscInt ci[3];
    cell_of(xp, ci);
    if (near_[ci[0] + nc[0] * (ci[1] + nc[1] * ci[2])]) {
      keep[p] = 1;
      continue;
    }
    PetscInt a[3], b[3];
    span(h[p * hstride], ci, a, b);
    const PetscInt n = S(b[0] + 1, b[1] + 1, b[2] + 1) - S(a[0], b[1] + 1, b[2] + 1) - S(b[0] + 1, a[1], b[2] + 1) - S(b[0] + 1, b[1] + 1, a[2]) +
                       S(a[0], a[1], b[2] + 1) + S(a[0], b[1] + 1, a[2]) + S(b[0] + 1, a[1], a[2]) - S(a[0], a[1], a[2]);
    keep[p] = n > 0;
  }
}

}  // namespace spmhd
