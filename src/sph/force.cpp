#include "sph/force.hpp"

#include <cmath>
#include <vector>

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

// MHD: Maxwell stress (and subtraction) from lp.B; INDUCTION: also the direct-B rates (induction,
// div B, cleaning, artificial resistivity) of -mhd_formulation b. The potential formulations write
// their own rates after this pass (mhd/potentials.cpp).
// Each pair once (symmetric): the pass visits the pair (i, j) of two owned particles from the
// smaller index and adds both sides, i's with m_j and j's with m_i (every pair term below is
// antisymmetric or symmetric under i <-> j); a ghost j gets no share (its owner adds it). The
// sums per particle go into their rate slots (acceleration, du/dt, induction) and into Acc (the
// rest), and the rates are formed from them once every pair is done.
template <class K, bool MHD, bool INDUCTION>
PetscErrorCode ForcePassT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscReal *rates, ForceResult *res, PetscReal *divBout, PetscReal *dt_each) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim), R2 = K::radius * K::radius;
  const PetscInt nvar = lay.nvar, iu = lay.iu, nown = lp.nown;
  const bool adiabatic = par.eos == Eos::Adiabatic;
  const PetscReal beta = par.av_beta, alpha_u = par.ac_alpha;
  const MhdParams &mp = par.mhd;
  const PetscReal mu0inv = 1.0 / mp.mu0, ch = lp.ch;
  const bool constrained = mp.cleaning == Cleaning::Constrained, cleaning = mp.cleaning != Cleaning::None;
  const bool resist = mp.ar != ArSwitch::None;
  // Fixed kinematic particles: the Eulerian induction is the formulation's (mhd/potentials.cpp, RatesB).
  const bool lagrangian = par.kin.flow == KinematicFlow::None || !par.kin.fixed;
  const PetscInt *nb = nl.Data();
  // Per-particle factors of the pair terms, once per pass instead of once per pair: 1/h,
  // sigma/h^(dim+1), 1/(Omega rho), 1/(Omega rho^2) and 1/Omega.
  struct PairFactors {
    PetscReal hinv, fac, rhoO, rhoO2, Oinv;
  };
  std::vector<PairFactors> pf(lp.nloc);
  for (PetscInt j = 0; j < lp.nloc; ++j) {
    const PetscReal hinv = 1.0 / lp.Q(j, qH), Oinv = 1.0 / lp.Q(j, qOmega), rhoinv = 1.0 / lp.Q(j, qRho);
    pf[j] = {hinv, sigma * IntPow(hinv, dim + 1), Oinv * rhoinv, Oinv * rhoinv * rhoinv, Oinv};
  }
  // Pair sums of an owned particle: acceleration, du/dt, the largest signal speed; MHD: induction,
  // div B (difference form), grad psi, the subtraction sum and the artificial resistivity. The
  // sums from the pairs visited from i (Share) go, with those from earlier particles, into the
  // rate slots of i for the acceleration (iv), du/dt (iu) and the induction (iB), and into Acc for
  // the others: Acc is all the pass allocates per particle.
  struct Share {
    PetscReal a[3], du, vsig, dB[3], dBres[3], gpsi[3], divB, sdiv;
  };
  struct Acc {
    PetscReal vsig, dBres[3], gpsi[3], divB, sdiv;
  };
  std::vector<Acc> acc(nown);
  for (PetscInt i = 0; i < nown; ++i) {
    acc[i] = Acc{};
    acc[i].vsig = lp.Q(i, qVsig);
    PetscReal *Fi = rates + i * nvar;
    for (int d = 0; d < 3; ++d) Fi[lay.iv + d] = 0;
    if (adiabatic) Fi[iu] = 0;
    if (INDUCTION)
      for (int d = 0; d < 3; ++d) Fi[lay.iB + d] = 0;
  }
  for (PetscInt i = 0; i < nown; ++i) {
    const bool to_i = lp.Q(i, qFlag) == 0;  // boundary particles get no rates but act on others
    const PetscReal *xi = lp.X(i), *vi = xi + 3;
    const PetscReal hi = lp.Q(i, qH), rhoi = lp.Q(i, qRho), Pi = lp.Q(i, qP), vfi = lp.Q(i, qVsig), mi = lp.Q(i, qM);
    const PetscReal alphai = lp.Q(i, qAlpha), ui = adiabatic ? xi[iu] : 0;
    const PetscReal hinvi = pf[i].hinv, faci = pf[i].fac, rhoOi = pf[i].rhoO, rhoO2i = pf[i].rhoO2;
    Share s{};  // i's share of the pairs visited from i
    s.vsig = vfi;
    const PetscReal *Bi = MHD ? lp.Bv(i) : nullptr;
    const PetscReal B2i = MHD ? Bi[0] * Bi[0] + Bi[1] * Bi[1] + Bi[2] * Bi[2] : 0;
    const PetscReal psii = MHD && cleaning ? lp.psi[i] : 0;
    for (PetscInt k = nl.Begin(i); k < nl.End(i); ++k) {
      const PetscInt j = nb[k];
      const bool owned = j < nown;
      if (owned && j < i) continue;  // visited from j
      const bool to_j = owned && lp.Q(j, qFlag) == 0;
      if (!to_i && !to_j) continue;
      const PetscReal *xj = lp.X(j), *vj = xj + 3;
      const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      PetscReal r2 = 0;
      for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
      const PetscReal hj = lp.Q(j, qH);
      const bool in_i = r2 < R2 * hi * hi, in_j = r2 < R2 * hj * hj;
      if (!(in_i || in_j) || r2 == 0) continue;
      const PetscReal rr = std::sqrt(r2), rinv = 1.0 / rr;
      const PetscReal rhat[3] = {dx[0] * rinv, dx[1] * rinv, dx[2] * rinv};
      const PairFactors &fj = pf[j];
      // F = dW/dr (<= 0) at h_i and at h_j
      const PetscReal Fwi = in_i ? faci * K::df(rr * hinvi) : 0.0;
      const PetscReal Fwj = in_j ? fj.fac * K::df(rr * fj.hinv) : 0.0;
      const PetscReal mj = lp.Q(j, qM), rhoj = lp.Q(j, qRho), Pj = lp.Q(j, qP), vfj = lp.Q(j, qVsig);
      const PetscReal rhoOj = fj.rhoO, rhoO2j = fj.rhoO2;
      const PetscReal dv[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      const PetscReal vdotr = dv[0] * rhat[0] + dv[1] * rhat[1] + dv[2] * rhat[2];  // the same seen from j
      PetscReal qi = 0, qj = 0;
      if (vdotr < 0) {
        qi = -0.5 * rhoi * alphai * (vfi + beta * -vdotr) * vdotr;
        qj = -0.5 * rhoj * lp.Q(j, qAlpha) * (vfj + beta * -vdotr) * vdotr;
      }
      const PetscReal vsig = 0.5 * (vfi + vfj) + (vdotr < 0 ? beta * -vdotr : 0.0);
      const PetscReal pi_ = (Pi + qi) * rhoO2i, pj_ = (Pj + qj) * rhoO2j;
      const PetscReal G = pi_ * Fwi + pj_ * Fwj;  // dv_i/dt -= m_j G r_hat, dv_j/dt += m_i G r_hat
      Acc *sj = to_j ? &acc[j] : nullptr;
      PetscReal *aj = to_j ? rates + j * nvar + lay.iv : nullptr, *duj = to_j && adiabatic ? rates + j * nvar + iu : nullptr;
      s.vsig = std::max(s.vsig, vsig);
      for (int d = 0; d < 3; ++d) s.a[d] -= mj * G * rhat[d];
      if (sj) {
        sj->vsig = std::max(sj->vsig, vsig);
        for (int d = 0; d < 3; ++d) aj[d] += mi * G * rhat[d];
      }
      if (adiabatic) {
        s.du += mj * pi_ * vdotr * Fwi;
        if (sj) *duj += mi * pj_ * vdotr * Fwj;
        if (alpha_u > 0) {
          const PetscReal uj = xj[iu];
          const PetscReal vsigu = std::sqrt(std::fabs(Pi - Pj) * 2.0 / (rhoi + rhoj));
          const PetscReal C = alpha_u * vsigu * (ui - uj) * 0.5 * (Fwi * rhoOi + Fwj * rhoOj);
          s.du += mj * C;
          if (sj) *duj -= mi * C;
        }
      }
      if constexpr (MHD) {
        const PetscReal *Bj = lp.Bv(j);
        const PetscReal B2j = Bj[0] * Bj[0] + Bj[1] * Bj[1] + Bj[2] * Bj[2];
        const PetscReal Bir = Bi[0] * rhat[0] + Bi[1] * rhat[1] + Bi[2] * rhat[2];
        const PetscReal Bjr = Bj[0] * rhat[0] + Bj[1] * rhat[1] + Bj[2] * rhat[2];
        // Maxwell stress (Price 2012 eq. 103): dv_i/dt += sum_j m_j [M_i.r F_i/(Omega_i rho_i^2) + M_j.r F_j/(Omega_j rho_j^2)],
        // magnetic part M.r = (B (B.r) - B^2/2 r)/mu0; the bracket X changes sign from j.
        const PetscReal wi = Fwi * rhoO2i * mu0inv, wj = Fwj * rhoO2j * mu0inv;
        for (int d = 0; d < 3; ++d) {
          const PetscReal X = wi * (Bi[d] * Bir - 0.5 * B2i * rhat[d]) + wj * (Bj[d] * Bjr - 0.5 * B2j * rhat[d]);
          s.a[d] += mj * X;
          if (sj) aj[d] -= mi * X;
        }
        // Borve subtraction: sum_j m_j [B_i.r F_i/(Omega_i rho_i^2) + B_j.r F_j/(Omega_j rho_j^2)]
        const PetscReal Y = wi * Bir + wj * Bjr;
        s.sdiv += mj * Y;
        if (sj) sj->sdiv -= mi * Y;
      }
      if constexpr (INDUCTION) {
        const PetscReal *Bj = lp.Bv(j);
        const PetscReal Bir = Bi[0] * rhat[0] + Bi[1] * rhat[1] + Bi[2] * rhat[2];
        const PetscReal Bjr = Bj[0] * rhat[0] + Bj[1] * rhat[1] + Bj[2] * rhat[2];
        // Induction (Price 2012 eq. 111): dB_i/dt = -(1/(Omega_i rho_i)) sum_j m_j [v_ij (B_i.grad W) - B_i (v_ij.grad W)];
        // from j: v_ji (B_j.r_ji) = v_ij (B_j.r) and v_ji.r_ji = v_ij.r.
        if (lagrangian)
          for (int d = 0; d < 3; ++d) {
            s.dB[d] += mj * Fwi * (dv[d] * Bir - Bi[d] * vdotr);
            if (sj) rates[j * nvar + lay.iB + d] += mi * Fwj * (dv[d] * Bjr - Bj[d] * vdotr);
          }
        // div B_i = -(1/(Omega_i rho_i)) sum_j m_j (B_i - B_j).grad W(h_i); (B_j - B_i).r_ji = (B_i - B_j).r
        s.divB += mj * Fwi * (Bir - Bjr);
        if (sj) sj->divB += mi * Fwj * (Bir - Bjr);
        if (cleaning) {
          // grad psi: symmetric (constrained: conjugate to the difference div B, Tricco & Price 2012)
          // or difference form (Dedner / Price & Monaghan 2005); r_ji = -r.
          const PetscReal psij = lp.psi[j];
          if (constrained) {
            const PetscReal g = psii * Fwi * rhoO2i + psij * Fwj * rhoO2j;
            for (int d = 0; d < 3; ++d) {
              s.gpsi[d] += mj * g * rhoi * rhat[d];
              if (sj) sj->gpsi[d] -= mi * g * rhoj * rhat[d];
            }
          } else {
            for (int d = 0; d < 3; ++d) {
              s.gpsi[d] += mj * (psij - psii) * Fwi * rhoOi * rhat[d];
              if (sj) sj->gpsi[d] -= mi * (psii - psij) * Fwj * rhoOj * rhat[d];
            }
          }
        }
        if (resist) {
          // Artificial resistivity (Price 2018 eq. 182): dB_i/dt += rho_i sum_j m_j alpha_B v_sig,B (B_i - B_j) Fbar/(2 rhobar^2),
          // v_sig,B = |v_ij x r|, and the heating du_i/dt -= sum_j m_j alpha_B v_sig,B |B_i - B_j|^2 Fbar/(4 mu0 rhobar^2).
          const PetscReal cx[3] = {dv[1] * rhat[2] - dv[2] * rhat[1], dv[2] * rhat[0] - dv[0] * rhat[2], dv[0] * rhat[1] - dv[1] * rhat[0]};
          const PetscReal vsigB = std::sqrt(cx[0] * cx[0] + cx[1] * cx[1] + cx[2] * cx[2]);
          const PetscReal alphaB = mp.ar == ArSwitch::Const ? mp.ar_alpha : 0.5 * (lp.Q(i, qAlphaB) + lp.Q(j, qAlphaB));
          const PetscReal Fbar = 0.5 * (Fwi * pf[i].Oinv + Fwj * fj.Oinv);
          const PetscReal rhobar = 0.5 * (rhoi + rhoj);
          const PetscReal S = alphaB * vsigB * Fbar / (rhobar * rhobar);
          PetscReal dB2 = 0;
          for (int d = 0; d < 3; ++d) {
            const PetscReal e = Bi[d] - Bj[d];
            s.dBres[d] += mj * S * e;
            if (sj) sj->dBres[d] -= mi * S * e;
            dB2 += e * e;
          }
          if (adiabatic) {
            s.du -= 0.25 * mj * S * dB2 * mu0inv;
            if (sj) *duj -= 0.25 * mi * S * dB2 * mu0inv;
          }
        }
      }
    }
    Acc &ai = acc[i];
    PetscReal *Fi = rates + i * nvar;
    for (int d = 0; d < 3; ++d) {
      Fi[lay.iv + d] += s.a[d];
      if (INDUCTION) Fi[lay.iB + d] += s.dB[d];
      ai.dBres[d] += s.dBres[d];
      ai.gpsi[d] += s.gpsi[d];
    }
    if (adiabatic) Fi[iu] += s.du;
    ai.divB += s.divB;
    ai.sdiv += s.sdiv;
    ai.vsig = std::max(ai.vsig, s.vsig);
  }
  ForceResult r;
  for (PetscInt i = 0; i < nown; ++i) {
    PetscReal *Fi = rates + i * nvar;
    // The pair sums held in the rate slots, before the slots get the rates.
    PetscReal sa[3], sdB[3];
    for (int d = 0; d < 3; ++d) {
      sa[d] = Fi[lay.iv + d];
      sdB[d] = INDUCTION ? Fi[lay.iB + d] : 0;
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
      const PetscReal norm = -pf[i].rhoO;  // -1/(Omega_i rho_i)
      PetscReal dBdt[3];
      for (int d = 0; d < 3; ++d) dBdt[d] = norm * sdB[d] - s.gpsi[d] + 0.5 * rhoi * s.dBres[d];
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
                         PetscReal *rates, ForceResult *res, PetscReal *divB, PetscReal *dt_each) {
  PetscFunctionBegin;
  if (par.mhd.on && par.mhd.formulation == Formulation::B) {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), true, true>(par, lay, nl, lp, rates, res, divB, dt_each); }));
  } else if (par.mhd.on) {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), true, false>(par, lay, nl, lp, rates, res, nullptr, dt_each); }));
  } else {
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k), false, false>(par, lay, nl, lp, rates, res, nullptr, dt_each); }));
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
