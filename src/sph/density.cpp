#include "sph/density.hpp"

#include <algorithm>
#include <cmath>

#include "core/tight.hpp"

namespace spmhd {

namespace {

template <class K>
struct DensitySums {
  PetscReal rho, dwdh;  // sum_j m_j W(h), sum_j m_j dW/dh
  // With GRAD: sum_j g_ij v_ij.x_ij, sum_j g_ij v_ij x x_ij, sum_j g_ij x_ij (b_i - b_j) (tp13), g_ij = m_j |W'(h)| / r.
  PetscReal divv = 0, curl[3] = {0, 0, 0}, gb[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};

// rho and d rho/dh at trial h for particle i over its list (plus the self term); with GRAD also the
// velocity (and, with TP13, field) gradient sums at the same h, so the pass that converges needs no
// second loop.
template <class K, bool GRAD, bool TP13>
inline DensitySums<K> Sums(const LocalParticles &lp, const NeighbourList &nl, PetscInt i, PetscReal h, int dim,
                           PetscReal sigma, PetscInt iB) {
  const PetscReal *xi = lp.X(i), *vi = xi + 3;
  const PetscReal *bi = TP13 ? xi + iB : nullptr;
  const PetscReal hinv = 1.0 / h, hd = IntPow(hinv, dim);
  const PetscReal r2max = K::radius * K::radius * h * h;
  DensitySums<K> s{};
  PetscReal rho = 0, dwdh = 0;
  const PetscInt *nb = nl.Data();
  for (PetscInt k = nl.Begin(i); k < nl.End(i); ++k) {
    const PetscInt j = nb[k];
    const PetscReal *xj = lp.X(j);
    const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    PetscReal r2 = 0;
    for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
    if (r2 >= r2max) continue;
    const PetscReal rr = std::sqrt(r2), q = rr * hinv;
    PetscReal f, df;
    K::fdf(q, f, df);
    const PetscReal mj = lp.Q(j, qM);
    rho += mj * f;
    dwdh -= mj * (dim * f + q * df);
    if constexpr (GRAD) {
      if (r2 == 0) continue;
      const PetscReal g = mj * df / rr, *vj = xj + 3;
      const PetscReal dv[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      s.divv += g * (dv[0] * dx[0] + dv[1] * dx[1] + dv[2] * dx[2]);
      s.curl[0] += g * (dv[1] * dx[2] - dv[2] * dx[1]);
      s.curl[1] += g * (dv[2] * dx[0] - dv[0] * dx[2]);
      s.curl[2] += g * (dv[0] * dx[1] - dv[1] * dx[0]);
      if constexpr (TP13) {
        const PetscReal *bj = xj + iB;
        for (int a = 0; a < 3; ++a)
          for (int c = 0; c < 3; ++c) s.gb[a][c] += g * dx[a] * (bi[c] - bj[c]);
      }
    }
  }
  const PetscReal mi = lp.Q(i, qM), f0 = K::f(0.0);
  rho += mi * f0;
  dwdh -= mi * dim * f0;
  s.rho = rho * sigma * hd;
  s.dwdh = dwdh * sigma * hd * hinv;
  if constexpr (GRAD) {  // sigma h^-(dim+1) of grad W
    const PetscReal fac = sigma * hd * hinv;
    s.divv *= fac;
    for (int a = 0; a < 3; ++a) {
      s.curl[a] *= fac;
      for (int c = 0; c < 3; ++c) s.gb[a][c] *= fac;
    }
  }
  return s;
}

template <class K, bool TP13>
PetscErrorCode DensityPassT(const Params &par, const StateLayout &lay, const NeighbourList &nl, PetscReal skin, LocalParticles &lp,
                            DensityResult *res) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim);
  const PetscReal hf = par.hfact;
  const PetscInt iB = lay.iB;
  DensityResult r;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscReal mi = lp.Q(i, qM);
    const PetscReal hreach = nl.Reach(i, skin);
    PetscReal h = lp.Q(i, qH);
    auto rho_h = [&](PetscReal hh) { return mi * IntPow(hf / hh, dim); };
    bool ok = false, outgrown = false;
    PetscInt it = 0;
    DensitySums<K> s{};
    // rho_h(h) - rho(h) > 0 below the root and < 0 above it: the Newton iterates bracket it.
    PetscReal lo = 0, hi = PETSC_MAX_REAL;
    for (it = 1; it <= 30; ++it) {
      s = Sums<K, true, TP13>(lp, nl, i, h, dim, sigma, iB);
      ++r.n_sums;
      const PetscReal rh = rho_h(h);
      const PetscReal fun = rh - s.rho;
      const PetscReal dfun = -dim * rh / h - s.dwdh;
      if (fun > 0) lo = std::max(lo, h);
      else hi = std::min(hi, h);
      PetscReal hnew = h - fun / dfun;
      if (!(hnew > 0.5 * h && hnew < 2.0 * h)) break;  // Newton is leaving its basin: bisect
      // A kernel with a jump at its cut-off (the truncated Gaussian) can put the root on a jump of
      // rho(h), where Newton bounces across it: after a few iterations, bisect in the bracket.
      if (it >= 8 && lo > 0 && hi < PETSC_MAX_REAL) break;
      if (hnew > hreach) {
        outgrown = true;
        h = hnew;
        break;
      }
      // Converged: keep the h the sums were taken at (h and rho then satisfy rho = m (hfact/h)^dim to
      // -sph_htol, while rho, Omega and the gradients below are consistent at one h), saving a pass.
      if (std::fabs(hnew - h) < par.htol * h) {
        ok = true;
        break;
      }
      h = hnew;
    }
    if (!ok && !outgrown) {
      // Bisection on rho_h(h) - rho(h), which is positive for small h and negative for large h.
      ++r.n_bisect;
      auto F = [&](PetscReal hh) { return rho_h(hh) - Sums<K, false, false>(lp, nl, i, hh, dim, sigma, iB).rho; };
      PetscReal a = lo > 0 ? lo : std::min(lp.Q(i, qH), hreach), b = hi < PETSC_MAX_REAL ? std::min(hi, hreach) : a;
      while (F(a) < 0 && a > 1e-6 * b) a *= 0.8;
      // Widen up to the list's reach, not past it: a root inside the reach needs no new search.
      PetscReal Fb;
      while ((Fb = F(b)) > 0 && b < hreach) b = std::min(1.25 * b, hreach);
      if (Fb > 0) {  // the root lies beyond the list's reach: search again there
        outgrown = true;
        h = 1.25 * hreach;
      } else {
        for (int k = 0; k < 200 && (b - a) > par.htol * a; ++k) {
          const PetscReal c = 0.5 * (a + b);
          if (rho_h(c) - Sums<K, false, false>(lp, nl, i, c, dim, sigma, iB).rho > 0) a = c;
          else b = c;
        }
        h = 0.5 * (a + b);
        s = Sums<K, true, TP13>(lp, nl, i, h, dim, sigma, iB);
        ok = true;
      }
    }
    r.max_iter = std::max(r.max_iter, it);
    if (outgrown) {
      ++r.n_outgrown;
      lp.Q(i, qH) = h;
      continue;
    }
    const PetscReal rho = s.rho;  // the SPH sum at h (equal to rho_h(h) to -sph_htol)
    lp.Q(i, qH) = h;
    lp.Q(i, qRho) = rho;
    lp.Q(i, qOmega) = 1.0 + h / (dim * rho) * s.dwdh;
    // div v_i = -(1/(Omega_i rho_i)) sum_j m_j v_ij . grad_i W_ij(h_i); curl v likewise with x
    // (the sums came with the density sums at this h).
    const PetscReal divv = s.divv, *curl = s.curl;
    const PetscReal *bi = TP13 ? lp.X(i) + iB : nullptr;
    const PetscReal norm = 1.0 / (lp.Q(i, qOmega) * rho);
    lp.Q(i, qDivv) = -divv * norm;
    lp.curlv[i] = std::sqrt(curl[0] * curl[0] + curl[1] * curl[1] + curl[2] * curl[2]) * norm;
    if constexpr (TP13) {
      // Tricco & Price 2013 switch alpha_B = min(h |grad B|/|B|, alpha_max) from the integrated field
      // b (B, or B/rho whose h|grad b|/|b| equals the B ratio up to the density-gradient term).
      PetscReal g2 = 0;
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c) g2 += s.gb[a][c] * s.gb[a][c];
      const PetscReal bmag = std::sqrt(bi[0] * bi[0] + bi[1] * bi[1] + bi[2] * bi[2]);
      const PetscReal ratio = bmag > 0 ? h * std::sqrt(g2) * norm / bmag : par.mhd.ar_alpha;
      lp.Q(i, qAlphaB) = std::min(ratio, par.mhd.ar_alpha);
    }
  }
  *res = r;
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode DensityPass(const Params &par, const StateLayout &lay, const NeighbourList &nl, PetscReal skin, LocalParticles &lp,
                           DensityResult *res) {
  PetscFunctionBegin;
  if ((PetscInt)lp.curlv.size() < lp.nown) ResizeTight(lp.curlv, lp.nown);
  if (par.mhd.on && par.mhd.ar == ArSwitch::TP13 && par.mhd.formulation == Formulation::B) {  // potentials: mhd/potentials.cpp
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return DensityPassT<decltype(k), true>(par, lay, nl, skin, lp, res); }));
  } else {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return DensityPassT<decltype(k), false>(par, lay, nl, skin, lp, res); }));
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
