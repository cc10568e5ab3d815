#include "sph/force.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/tight.hpp"

namespace spmhd {

namespace {

// Borve et al. (2001) subtraction weight with the plasma-beta ramp of Price et al. (2018, sec. 2.11.2):
// 1 for beta < beta_max/5, falling linearly to 0 at beta_max.
inline PetscReal SubtractWeight(const MhdParams &mp, PetscReal P, PetscReal B2) {
  if (!mp.divb_subtract) return 0;
  if (mp.subtract_beta <= 0) return 1;
  const PetscReal beta = B2 > 0 ? 2 * mp.mu0 * P / B2 : PETSC_MAX_REAL;
  const PetscReal b0 = 0.2 * mp.subtract_beta;
  if (beta <= b0) return 1;
  if (beta >= mp.subtract_beta) return 0;
  return (mp.subtract_beta - beta) / (mp.subtract_beta - b0);
}

// MHD: Maxwell stress (and subtraction) from B (lp.Bv: the state slot, or lp.B); INDUCTION: also the direct-B rates (induction,
// div B, cleaning, artificial resistivity) of -mhd_formulation b. The potential formulations write
// their own rates after this pass (mhd/potentials.cpp).
// Each pair once (symmetric): the pass visits the pair (i, j) of two owned particles from the
// smaller index and adds both sides, i's with m_j and j's with m_i (every pair term below is
// antisymmetric or symmetric under i <-> j); a ghost j gets no share (its owner adds it). The
// sums per particle go into their rate slots (acceleration, du/dt, induction; for the B formulation
// the rest of dB/dt in the position slots until the end) and into Acc (the
// rest), and the rates are formed from them once every pair is done.
template <class K, bool MHD, bool INDUCTION>
PetscErrorCode ForcePassT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscReal *rates, ForceResult *res, PetscReal *divBout, PetscReal *dt_each, PetscReal *uimp,
                          SupportPairs *pairs) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim), R2 = K::radius * K::radius;
  const PetscInt nvar = lay.nvar, iu = lay.iu, nown = lp.nown;
  const bool adiabatic = par.eos == Eos::Adiabatic;
  const PetscReal beta = par.av_beta, alpha_u = par.ac_alpha;
  const MhdParams &mp = par.mhd;
  const PetscReal mu0inv = 1.0 / mp.mu0, ch = lp.ch;
  const bool constrained = mp.cleaning == Cleaning::Constrained, cleaning = mp.cleaning != Cleaning::None;
  const bool resist = mp.ar != ArSwitch::None, ar_const = mp.ar == ArSwitch::Const;
  // Fixed kinematic particles: the Eulerian induction is the formulation's (mhd/potentials.cpp, RatesB).
  const bool lagrangian = par.kin.flow == KinematicFlow::None || !par.kin.fixed;
  // Per-particle factors of the pair terms, once per pass instead of once per pair: 1/h,
  // sigma/h^(dim+1), 1/(Omega rho) and 1/(Omega rho^2) (1/Omega, for the resistivity's Fbar, is
  // the third times rho).
  enum PairFactor : int { fHinv = 0, fFac, fRhoO, fRhoO2, kPf };
  std::vector<PetscReal> pf = TightArray<PetscReal>((size_t)kPf * lp.nloc);
  for (PetscInt j = 0; j < lp.nloc; ++j) {
    const PetscReal hinv = 1.0 / lp.Q(j, qH), Oinv = 1.0 / lp.Q(j, qOmega), rhoinv = 1.0 / lp.Q(j, qRho);
    PetscReal *f = &pf[(size_t)kPf * j];
    f[fHinv] = hinv, f[fFac] = sigma * IntPow(hinv, dim + 1), f[fRhoO] = Oinv * rhoinv, f[fRhoO2] = Oinv * rhoinv * rhoinv;
  }
  // Pair sums of an owned particle: acceleration, du/dt, the largest signal speed; MHD: induction,
  // div B (difference form), grad psi, the subtraction sum and the artificial resistivity. The
  // sums from the pairs visited from i (Share) go, with those from earlier particles, into the
  // rate slots of i for the acceleration (iv), du/dt (iu) and the induction (iB), and for the
  // B formulation into the position slots (ix, free until the end) for the rest of dB/dt,
  // T = grad psi - rho (artificial resistivity sum)/2, and into Acc for the others: Acc is all the
  // pass allocates per particle.
  struct Share {
    PetscReal a[3], du, vsig, dB[3], dBres[3], gpsi[3], divB, sdiv;
  };
  struct Acc {
    PetscReal vsig, divB, sdiv;
  };
  std::vector<Acc> acc = TightArray<Acc>(nown);
  for (PetscInt i = 0; i < nown; ++i) {
    acc[i] = Acc{};
    acc[i].vsig = lp.Q(i, qVsig);
    PetscReal *Fi = rates + i * nvar;
    for (int d = 0; d < 3; ++d) Fi[lay.iv + d] = 0;
    if (adiabatic) Fi[iu] = 0;
    if (INDUCTION)
      for (int d = 0; d < 3; ++d) Fi[lay.iB + d] = 0, Fi[lay.ix + d] = 0;
  }
  // The pairs visited from i, gathered (j, x_ij, r^2) so that the pair terms below run as one
  // vectorised loop over them, and j's shares of each pair, scattered to j after that loop.
  PetscInt cap = 0;
  for (PetscInt i = 0; i < nown; ++i) cap = std::max(cap, nl.Count(i));
  PetscInt64 npairs = 0;
  enum Out : int { oA = 0, oDu = 3, oVsig, oDB, oDBres = 8, oGpsi = 11, oDivB = 14, oSdiv, kOut };
  std::vector<PetscInt> pj(cap);
  std::vector<PetscReal> pbuf((7 + kOut) * (size_t)cap);
  PetscReal *px[3] = {pbuf.data(), pbuf.data() + cap, pbuf.data() + 2 * cap}, *pr2 = pbuf.data() + 3 * cap;
  // u_j, psi_j and alpha_B,j, gathered only when their terms run
  PetscReal *pu = pbuf.data() + 4 * cap, *ppsi = pbuf.data() + 5 * cap, *paB = pbuf.data() + 6 * cap;
  PetscReal *out[kOut];
  for (int o = 0; o < kOut; ++o) out[o] = pbuf.data() + (7 + o) * (size_t)cap;
  const bool heat_u = adiabatic && alpha_u > 0, alphaB_j = INDUCTION && resist && !ar_const;
  // Weights of the optional pair terms (the pair loop tests no option): conductivity, Lagrangian
  // induction, symmetric grad psi, constant and averaged alpha_B.
  const PetscReal w_cond = heat_u ? alpha_u : 0.0, w_lag = lagrangian ? 1.0 : 0.0, w_sym = constrained ? 1.0 : 0.0;
  const PetscReal aB_const = resist && ar_const ? mp.ar_alpha : 0.0, aB_avg = alphaB_j ? 1.0 : 0.0;
  const PetscReal *S = lp.S.data(), *Q = lp.q.data(), *Bl = MHD ? lp.BBase() : nullptr;
  const PetscInt Bst = lp.BStride();
  const PetscReal *pfa = pf.data();
  // Individual time steps (uimp): the conduction is an exchange over the step of the finer
  // particle of the pair, taken at its end by both (after the pair loop, from each pair's C);
  // kb: each particle's bin and the step it has just completed.
  const bool cross = uimp != nullptr && heat_u;
  const PetscReal w_rate_c = cross ? 0.0 : 1.0;  // the conduction as a rate (global steps) or exchanged
  const PetscReal *kb = cross ? lp.kb.data() : nullptr;
  // C of each pair (below) and, exchanged, j's bin, completed step and whether it is not a boundary
  // particle (1, else 0), gathered with j's row
  std::vector<PetscReal> oCv = TightArray<PetscReal>((cross ? 4 : 1) * (size_t)cap);
  PetscReal *oC = oCv.data(), *pkj = cross ? oC + cap : nullptr, *pwj = cross ? oC + 2 * cap : nullptr, *pfree = cross ? oC + 3 * cap : nullptr;
  if (pairs) {
    pairs->begin.assign(nown + 1, 0);
    pairs->j.clear();
  }
  for (PetscInt i = 0; i < nown; ++i) {
    const bool to_i = lp.Q(i, qFlag) == 0;  // boundary particles get no rates but act on others
    const PetscReal *xi = lp.X(i), *vi = xi + 3;
    const PetscReal hi = lp.Q(i, qH), rhoi = lp.Q(i, qRho), Pi = lp.Q(i, qP), vfi = lp.Q(i, qVsig), mi = lp.Q(i, qM);
    const PetscReal alphai = lp.Q(i, qAlpha), alphaBi = lp.Q(i, qAlphaB), ui = adiabatic ? xi[iu] : 0;
    const PetscReal *pfi = pfa + kPf * i;
    const PetscReal hinvi = pfi[fHinv], faci = pfi[fFac], rhoOi = pfi[fRhoO], rhoO2i = pfi[fRhoO2], Oinvi = rhoOi * rhoi;
    const PetscReal r2i = R2 * hi * hi;
    // Gather: the pairs this visit adds (j > i or a ghost, within R max(h_i, h_j), one side
    // receiving), without a branch per pair.
    PetscInt n = 0;
    nl.ForEach(i, [&](PetscInt j) {
      const bool owned = j < nown;
      if (owned && j < i) return;  // visited from j
      const PetscReal *xj = S + (size_t)j * nvar;
      const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      PetscReal r2 = 0;
      for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
      const PetscReal hj = Q[(size_t)j * kNq + qH];
      const bool to_j = owned && Q[(size_t)j * kNq + qFlag] == 0;
      pj[n] = j;
      for (int d = 0; d < 3; ++d) px[d][n] = dx[d];
      pr2[n] = r2;
      if (heat_u) pu[n] = xj[iu];
      if (INDUCTION && cleaning) ppsi[n] = lp.psi[j];
      if (alphaB_j) paB[n] = Q[(size_t)j * kNq + qAlphaB];
      if (cross) pkj[n] = kb[2 * j], pwj[n] = kb[2 * j + 1], pfree[n] = Q[(size_t)j * kNq + qFlag] == 0 ? 1.0 : 0.0;
      n += (to_i || to_j) && (r2 < r2i || r2 < R2 * hj * hj) && r2 > 0;
    });
    npairs += n;
    if (pairs) {
      pairs->j.insert(pairs->j.end(), pj.begin(), pj.begin() + n);
      pairs->begin[i + 1] = (PetscInt)pairs->j.size();
    }
    // i's share of the pairs visited from i
    PetscReal sa0 = 0, sa1 = 0, sa2 = 0, sdu = 0, svsig = vfi, sdB0 = 0, sdB1 = 0, sdB2 = 0;
    PetscReal sres0 = 0, sres1 = 0, sres2 = 0, sg0 = 0, sg1 = 0, sg2 = 0, sdivB = 0, ssdiv = 0;
    const PetscReal *Bi = MHD ? lp.Bv(i) : nullptr;
    const PetscReal Bi0 = MHD ? Bi[0] : 0, Bi1 = MHD ? Bi[1] : 0, Bi2 = MHD ? Bi[2] : 0;
    const PetscReal B2i = Bi0 * Bi0 + Bi1 * Bi1 + Bi2 * Bi2;
    const PetscReal psii = MHD && cleaning ? lp.psi[i] : 0;
    const PetscInt *J = pj.data();
    const PetscReal *dx0 = px[0], *dx1 = px[1], *dx2 = px[2];
    PetscReal *oa0 = out[oA], *oa1 = out[oA + 1], *oa2 = out[oA + 2], *odu = out[oDu], *ovsig = out[oVsig];
    PetscReal *odB0 = out[oDB], *odB1 = out[oDB + 1], *odB2 = out[oDB + 2], *odivB = out[oDivB], *osdiv = out[oSdiv];
    PetscReal *or0 = out[oDBres], *or1 = out[oDBres + 1], *or2 = out[oDBres + 2];
    PetscReal *og0 = out[oGpsi], *og1 = out[oGpsi + 1], *og2 = out[oGpsi + 2];
#pragma omp simd reduction(+ : sa0, sa1, sa2, sdu, sdB0, sdB1, sdB2, sres0, sres1, sres2, sg0, sg1, sg2, sdivB, ssdiv) reduction(max : svsig)
    for (PetscInt k = 0; k < n; ++k) {
      // No run-time option is tested in here (the vectoriser cannot mix them with per-pair
      // masks): each optional term is weighted by its factor above, 0 when it is off.
      const PetscInt j = J[k];
      const PetscInt js = j * nvar, jq = j * kNq, jb = Bst * j, jf = kPf * j;  // int offsets of j's rows, for the gathers
      const PetscReal r2 = pr2[k], rr = std::sqrt(r2), rinv = 1.0 / rr;
      const PetscReal rhat[3] = {dx0[k] * rinv, dx1[k] * rinv, dx2[k] * rinv};
      const PetscReal hj = Q[jq + qH], mj = Q[jq + qM], rhoj = Q[jq + qRho], Pj = Q[jq + qP], vfj = Q[jq + qVsig];
      const PetscReal alphaj = Q[jq + qAlpha];
      const PetscReal hinvj = pfa[jf + fHinv], facj = pfa[jf + fFac], rhoOj = pfa[jf + fRhoO], rhoO2j = pfa[jf + fRhoO2];
      const PetscReal Oinvj = rhoOj * rhoj;
      // F = dW/dr (<= 0) at h_i and at h_j
      const PetscReal Fwi = r2 < r2i ? faci * K::df(rr * hinvi) : 0.0;
      const PetscReal Fwj = r2 < R2 * hj * hj ? facj * K::df(rr * hinvj) : 0.0;
      const PetscReal dv[3] = {vi[0] - S[js + 3], vi[1] - S[js + 4], vi[2] - S[js + 5]};
      const PetscReal vdotr = dv[0] * rhat[0] + dv[1] * rhat[1] + dv[2] * rhat[2];  // the same seen from j
      // Artificial viscosity (Monaghan 1997, Price 2012 eq. 39) on approaching pairs
      const bool appr = vdotr < 0;
      const PetscReal qi = appr ? -0.5 * rhoi * alphai * (vfi + beta * -vdotr) * vdotr : 0.0;
      const PetscReal qjv = appr ? -0.5 * rhoj * alphaj * (vfj + beta * -vdotr) * vdotr : 0.0;
      const PetscReal vsig = 0.5 * (vfi + vfj) + (appr ? beta * -vdotr : 0.0);
      const PetscReal pi_ = (Pi + qi) * rhoO2i, pj_ = (Pj + qjv) * rhoO2j;
      const PetscReal G = pi_ * Fwi + pj_ * Fwj;  // dv_i/dt -= m_j G r_hat, dv_j/dt += m_i G r_hat
      svsig = std::max(svsig, vsig);
      ovsig[k] = vsig;
      PetscReal aj[3] = {mi * G * rhat[0], mi * G * rhat[1], mi * G * rhat[2]};
      sa0 -= mj * G * rhat[0], sa1 -= mj * G * rhat[1], sa2 -= mj * G * rhat[2];
      // du_i/dt = sum_j m_j (P_i + q_i)/(Omega_i rho_i^2) v_ij.r F_i (Price 2012 eq. 35 with the viscous heating)
      sdu += mj * pi_ * vdotr * Fwi;
      PetscReal duj = mi * pj_ * vdotr * Fwj;
      // Artificial conductivity (Price 2008): du_i/dt += sum_j m_j alpha_u v_sig,u (u_i - u_j) Fbar/rhobar
      const PetscReal vsigu = std::sqrt(std::fabs(Pi - Pj) * 2.0 / (rhoi + rhoj));
      const PetscReal C = w_cond * vsigu * (ui - pu[k]) * 0.5 * (Fwi * rhoOi + Fwj * rhoOj);
      sdu += w_rate_c * mj * C;
      duj -= w_rate_c * mi * C;
      oC[k] = C;
      if constexpr (MHD) {
        const PetscReal Bj[3] = {Bl[jb], Bl[jb + 1], Bl[jb + 2]};
        const PetscReal B2j = Bj[0] * Bj[0] + Bj[1] * Bj[1] + Bj[2] * Bj[2];
        const PetscReal Bir = Bi0 * rhat[0] + Bi1 * rhat[1] + Bi2 * rhat[2];
        const PetscReal Bjr = Bj[0] * rhat[0] + Bj[1] * rhat[1] + Bj[2] * rhat[2];
        // Maxwell stress (Price 2012 eq. 103): dv_i/dt += sum_j m_j [M_i.r F_i/(Omega_i rho_i^2) + M_j.r F_j/(Omega_j rho_j^2)],
        // magnetic part M.r = (B (B.r) - B^2/2 r)/mu0; the bracket X changes sign from j.
        const PetscReal wi = Fwi * rhoO2i * mu0inv, wj = Fwj * rhoO2j * mu0inv;
        const PetscReal X0 = wi * (Bi0 * Bir - 0.5 * B2i * rhat[0]) + wj * (Bj[0] * Bjr - 0.5 * B2j * rhat[0]);
        const PetscReal X1 = wi * (Bi1 * Bir - 0.5 * B2i * rhat[1]) + wj * (Bj[1] * Bjr - 0.5 * B2j * rhat[1]);
        const PetscReal X2 = wi * (Bi2 * Bir - 0.5 * B2i * rhat[2]) + wj * (Bj[2] * Bjr - 0.5 * B2j * rhat[2]);
        sa0 += mj * X0, sa1 += mj * X1, sa2 += mj * X2;
        aj[0] -= mi * X0, aj[1] -= mi * X1, aj[2] -= mi * X2;
        // Borve subtraction: sum_j m_j [B_i.r F_i/(Omega_i rho_i^2) + B_j.r F_j/(Omega_j rho_j^2)]
        const PetscReal Y = wi * Bir + wj * Bjr;
        ssdiv += mj * Y;
        osdiv[k] = -mi * Y;
        if constexpr (INDUCTION) {
          // Induction (Price 2012 eq. 111): dB_i/dt = -(1/(Omega_i rho_i)) sum_j m_j [v_ij (B_i.grad W) - B_i (v_ij.grad W)];
          // from j: v_ji (B_j.r_ji) = v_ij (B_j.r) and v_ji.r_ji = v_ij.r. (w_lag = 0: fixed kinematic particles.)
          const PetscReal Li = w_lag * mj * Fwi, Lj = w_lag * mi * Fwj;
          sdB0 += Li * (dv[0] * Bir - Bi0 * vdotr);
          sdB1 += Li * (dv[1] * Bir - Bi1 * vdotr);
          sdB2 += Li * (dv[2] * Bir - Bi2 * vdotr);
          odB0[k] = Lj * (dv[0] * Bjr - Bj[0] * vdotr);
          odB1[k] = Lj * (dv[1] * Bjr - Bj[1] * vdotr);
          odB2[k] = Lj * (dv[2] * Bjr - Bj[2] * vdotr);
          // div B_i = -(1/(Omega_i rho_i)) sum_j m_j (B_i - B_j).grad W(h_i); (B_j - B_i).r_ji = (B_i - B_j).r
          sdivB += mj * Fwi * (Bir - Bjr);
          odivB[k] = mi * Fwj * (Bir - Bjr);
          // grad psi (psi = 0 without cleaning): symmetric (constrained: conjugate to the difference
          // div B, Tricco & Price 2012; w_sym = 1) or difference form (Dedner / Price & Monaghan 2005); r_ji = -r.
          const PetscReal psij = ppsi[k];
          const PetscReal gsym = psii * Fwi * rhoO2i + psij * Fwj * rhoO2j;
          const PetscReal gi = mj * (w_sym * gsym * rhoi + (1 - w_sym) * (psij - psii) * Fwi * rhoOi);
          const PetscReal gj = -mi * (w_sym * gsym * rhoj + (1 - w_sym) * (psii - psij) * Fwj * rhoOj);
          sg0 += gi * rhat[0], sg1 += gi * rhat[1], sg2 += gi * rhat[2];
          og0[k] = gj * rhat[0], og1[k] = gj * rhat[1], og2[k] = gj * rhat[2];
          // Artificial resistivity (Price 2018 eq. 182): dB_i/dt += rho_i sum_j m_j alpha_B v_sig,B (B_i - B_j) Fbar/(2 rhobar^2),
          // v_sig,B = |v_ij x r|, and the heating du_i/dt -= sum_j m_j alpha_B v_sig,B |B_i - B_j|^2 Fbar/(4 mu0 rhobar^2);
          // alpha_B = a_const + w_avg (alpha_B,i + alpha_B,j)/2 (both 0 without it).
          const PetscReal cx[3] = {dv[1] * rhat[2] - dv[2] * rhat[1], dv[2] * rhat[0] - dv[0] * rhat[2], dv[0] * rhat[1] - dv[1] * rhat[0]};
          const PetscReal vsigB = std::sqrt(cx[0] * cx[0] + cx[1] * cx[1] + cx[2] * cx[2]);
          const PetscReal alphaB = aB_const + aB_avg * 0.5 * (alphaBi + paB[k]);
          const PetscReal Fbar = 0.5 * (Fwi * Oinvi + Fwj * Oinvj);
          const PetscReal rhobar = 0.5 * (rhoi + rhoj);
          const PetscReal Sr = alphaB * vsigB * Fbar / (rhobar * rhobar);
          const PetscReal e0 = Bi0 - Bj[0], e1 = Bi1 - Bj[1], e2 = Bi2 - Bj[2];
          sres0 += mj * Sr * e0, sres1 += mj * Sr * e1, sres2 += mj * Sr * e2;
          or0[k] = -mi * Sr * e0, or1[k] = -mi * Sr * e1, or2[k] = -mi * Sr * e2;
          const PetscReal dB2 = e0 * e0 + e1 * e1 + e2 * e2;
          sdu -= 0.25 * mj * Sr * dB2 * mu0inv;
          duj -= 0.25 * mi * Sr * dB2 * mu0inv;
        }
      }
      oa0[k] = aj[0], oa1[k] = aj[1], oa2[k] = aj[2];
      odu[k] = duj;
    }
    // Scatter: j's shares into its rate slots and Acc (owned, receiving j only), and its exchange.
    if (cross) {
      // Individual steps: m_i du_i = -m_j du_j = m_i m_j C dt_f, the change over the step dt_f of
      // the finer one of the pair, taken at its end (of the same bin: the longer of their steps,
      // which differ where the limiter woke one of them): i's unless j is a finer ghost (whose
      // rank takes both), j's when j is owned or coarser (a ghost of the same bin takes its own).
      // (j's share is added to every j, 0 where it takes none.)
      const PetscReal ki = kb[2 * i], wi = kb[2 * i + 1];
      PetscReal simp = 0;
      for (PetscInt k = 0; k < n; ++k) {
        const PetscInt j = J[k];
        const PetscReal kj = pkj[k], wj = pwj[k], mj = Q[(size_t)j * kNq + qM];
        const PetscReal wf = kj < ki ? wi : (kj > ki ? wj : std::max(wi, wj));
        const bool owned = j < nown;
        simp += owned || kj <= ki ? wf * mj * oC[k] : 0.0;
        uimp[j] -= (owned || kj < ki) && pfree[k] != 0 ? wf * mi * oC[k] : 0.0;
      }
      if (to_i) uimp[i] += simp;
    }
    for (PetscInt k = 0; k < n; ++k) {
      const PetscInt j = J[k];
      if (j >= nown || Q[(size_t)j * kNq + qFlag] != 0) continue;
      PetscReal *Fj = rates + (size_t)j * nvar;
      Acc &sj = acc[j];
      for (int d = 0; d < 3; ++d) Fj[lay.iv + d] += out[oA + d][k];
      if (adiabatic) Fj[iu] += odu[k];
      sj.vsig = std::max(sj.vsig, ovsig[k]);
      if (MHD) sj.sdiv += osdiv[k];
      if (INDUCTION) {
        if (lagrangian)
          for (int d = 0; d < 3; ++d) Fj[lay.iB + d] += out[oDB + d][k];
        sj.divB += odivB[k];
        const PetscReal hrhoj = 0.5 * Q[(size_t)j * kNq + qRho];
        if (cleaning)
          for (int d = 0; d < 3; ++d) Fj[lay.ix + d] += out[oGpsi + d][k];
        if (resist)
          for (int d = 0; d < 3; ++d) Fj[lay.ix + d] -= hrhoj * out[oDBres + d][k];
      }
    }
    const Share s{{sa0, sa1, sa2}, sdu, svsig, {sdB0, sdB1, sdB2}, {sres0, sres1, sres2}, {sg0, sg1, sg2}, sdivB, ssdiv};
    Acc &ai = acc[i];
    PetscReal *Fi = rates + i * nvar;
    for (int d = 0; d < 3; ++d) {
      Fi[lay.iv + d] += s.a[d];
      if (INDUCTION) Fi[lay.iB + d] += s.dB[d], Fi[lay.ix + d] += s.gpsi[d] - 0.5 * rhoi * s.dBres[d];
    }
    if (adiabatic) Fi[iu] += s.du;
    ai.divB += s.divB;
    ai.sdiv += s.sdiv;
    ai.vsig = std::max(ai.vsig, s.vsig);
  }
  ForceResult r;
  r.npairs = npairs;
  for (PetscInt i = 0; i < nown; ++i) {
    PetscReal *Fi = rates + i * nvar;
    // The pair sums held in the rate slots, before the slots get the rates.
    PetscReal sa[3], sdB[3], T[3];
    for (int d = 0; d < 3; ++d) {
      sa[d] = Fi[lay.iv + d];
      sdB[d] = INDUCTION ? Fi[lay.iB + d] : 0;
      T[d] = INDUCTION ? Fi[lay.ix + d] : 0;
    }
    const PetscReal sdu = adiabatic ? Fi[iu] : 0;
    for (PetscInt k = 0; k < nvar; ++k) Fi[k] = 0;
    if (lp.Q(i, qFlag) != 0) {  // boundary particle: moves with its fixed velocity, nothing else changes
      for (int d = 0; d < dim; ++d) Fi[lay.ix + d] = lp.X(i)[3 + d];
      if (dt_each) dt_each[i] = PETSC_MAX_REAL;
      continue;
    }
    const Acc &s = acc[i];
    const PetscReal *vi = lp.X(i) + 3;
    const PetscReal hi = lp.Q(i, qH), rhoi = lp.Q(i, qRho), Pi = lp.Q(i, qP);
    PetscReal vsigmax = s.vsig, du = sdu, vsig_own = s.vsig;  // vsig_own: without c_h when nothing is cleaned
    for (int d = 0; d < 3; ++d) {
      // Inactive axes: positions stay at 0 while v and B keep 3 components (2.5D MHD); the
      // hydro force has no component there, the magnetic tension may.
      Fi[lay.ix + d] = (d < dim) ? vi[d] : 0.0;
      Fi[lay.iv + d] = sa[d];
    }
    if constexpr (MHD) {
      const PetscReal *Bi = lp.Bv(i);
      const PetscReal fsub = SubtractWeight(mp, Pi, Bi[0] * Bi[0] + Bi[1] * Bi[1] + Bi[2] * Bi[2]);
      if (fsub > 0)
        for (int d = 0; d < 3; ++d) Fi[lay.iv + d] -= fsub * Bi[d] * s.sdiv;
      vsigmax = std::max(vsigmax, ch);
      if (cleaning) vsig_own = vsigmax;
    }
    if constexpr (INDUCTION) {
      const PetscReal *Bi = lp.Bv(i);
      const PetscReal psii = cleaning ? lp.psi[i] : 0;
      const PetscReal norm = -pfa[kPf * i + fRhoO];  // -1/(Omega_i rho_i)
      PetscReal dBdt[3];
      for (int d = 0; d < 3; ++d) dBdt[d] = norm * sdB[d] - T[d];
      const PetscReal divB = norm * s.divB;
      if (divBout) divBout[i] = divB;
      if (mp.induction == Induction::B) {
        for (int d = 0; d < 3; ++d) Fi[lay.iB + d] = dBdt[d];
      } else {
        // d(B/rho)/dt = (dB/dt)/rho - B/rho^2 drho/dt, drho/dt = -rho div v
        const PetscReal divv = lp.Q(i, qDivv);
        for (int d = 0; d < 3; ++d) Fi[lay.iB + d] = dBdt[d] / rhoi + Bi[d] / rhoi * divv;
      }
      if (mp.cleaning == Cleaning::Dedner) {
        // d psi/dt = -c_h^2 div B - psi/tau, tau = h/(sigma c_h)  (Dedner et al. 2002)
        Fi[lay.ipsi] = -ch * ch * divB - psii * lp.sigma_clean * ch / hi;
        // -mhd_clean_heat: the damped cleaning energy m psi^2/(2 mu0 c_h^2 rho) goes into u
        if (mp.clean_heat && adiabatic && ch > 0) du += psii * psii * lp.sigma_clean / (mp.mu0 * ch * rhoi * hi);
      } else if (constrained) {
        // d(psi/c_h)/dt = -c_h div B - (psi/c_h)/tau - (psi/c_h) div v/2  (Tricco, Price & Bate 2016, eq. 32)
        const PetscReal psit = ch > 0 ? psii / ch : 0;
        Fi[lay.ipsi] = -ch * divB - psit * lp.sigma_clean * ch / hi - 0.5 * psit * lp.Q(i, qDivv);
        if (mp.clean_heat && adiabatic) du += psit * psit * lp.sigma_clean * ch / (mp.mu0 * rhoi * hi);
      }
    }
    if (adiabatic) Fi[iu] = du;
    // (The global step keeps c_h in its Courant limit even without cleaning, as the step always had;
    // a particle's own step has it only when psi carries the cleaning waves.)
    const PetscReal dtc = par.cfl * hi / vsigmax, dtc_own = par.cfl * hi / vsig_own;
    const PetscReal amag = std::sqrt(Fi[lay.iv] * Fi[lay.iv] + Fi[lay.iv + 1] * Fi[lay.iv + 1] + Fi[lay.iv + 2] * Fi[lay.iv + 2]);
    const PetscReal dtf = amag > 0 ? par.cforce * std::sqrt(hi / amag) : PETSC_MAX_REAL;
    r.dt_courant = std::min(r.dt_courant, dtc);
    r.dt_force = std::min(r.dt_force, dtf);
    if (dt_each) dt_each[i] = std::min(dtc_own, dtf);
  }
  *res = r;
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode ForcePass(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                         PetscReal *rates, ForceResult *res, PetscReal *divB, PetscReal *dt_each, PetscReal *uimp,
                         SupportPairs *pairs) {
  PetscFunctionBegin;
  if (par.mhd.on && par.mhd.formulation == Formulation::B) {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), true, true>(par, lay, nl, lp, rates, res, divB, dt_each, uimp, pairs); }));
  } else if (par.mhd.on) {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), true, false>(par, lay, nl, lp, rates, res, nullptr, dt_each, uimp, pairs); }));
  } else {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), false, false>(par, lay, nl, lp, rates, res, nullptr, dt_each, uimp, pairs); }));
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
