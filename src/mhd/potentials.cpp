#include "mhd/potentials.hpp"

#include <cmath>

#include "mhd/mhd.hpp"
#include "mhd/pairs.hpp"

namespace spmhd {

namespace {

inline void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// ---- b: the direct-B scheme (induction equation in the force pass) ----
void SlotsB(const Params &par, StateLayout *lay) {
  lay->iB = lay->Add(par.mhd.induction == Induction::B ? "B" : "B_over_rho", 3);
  if (par.mhd.cleaning == Cleaning::Dedner) lay->ipsi = lay->Add("psi", 1);
  if (par.mhd.cleaning == Cleaning::Constrained) lay->ipsi = lay->Add("psi_over_ch", 1);
}
PetscErrorCode FieldB(const Params &par, const StateLayout &lay, const NeighbourList &, LocalParticles &lp) {
  MhdFillFields(par, lay, 0, lp.nown, lp);
  return 0;
}
// Fixed particles (-kinematic_particles fixed): the Eulerian kinematic induction dB/dt|_x = curl(v x B) (the force pass
// leaves the Lagrangian induction out), with E = v x B by the same SPH difference operator as curl A:
//   dB_i/dt = (1/(Omega_i rho_i)) sum_j m_j (E_i - E_j) x grad_i W_ij(h_i),
// so that on fixed particles it is the rate of curl A' of the vector potential (whose dA/dt|_x = v x B - grad phi).
// psi (or psi/c_h) is advected, d psi/dt|_x = d psi/dt - v.grad psi, so the cleaning equations hold in Eulerian form.
template <class K>
PetscErrorCode EulerianBT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, iv = lay.iv;
  const bool cleaning = lay.ipsi >= 0, constrained = par.mhd.cleaning == Cleaning::Constrained;
  const PetscReal psiscale = constrained ? (lp.ch > 0 ? 1.0 / lp.ch : 0.0) : 1.0;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *vi = &lp.S[i * nv + iv];
    PetscReal Ei[3], curl[3] = {0, 0, 0}, advpsi = 0;
    Cross(vi, lp.Bv(i), Ei);
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      PetscReal Ej[3], dE[3], c[3];
      Cross(&lp.S[j * nv + iv], lp.Bv(j), Ej);
      for (int l = 0; l < 3; ++l) dE[l] = Ei[l] - Ej[l];
      Cross(dE, dx, c);
      const PetscReal w = lp.Q(j, qM) * F / r;
      for (int l = 0; l < 3; ++l) curl[l] += w * c[l];
      if (cleaning) advpsi += w * (vi[0] * dx[0] + vi[1] * dx[1] + vi[2] * dx[2]) * (lp.psi[i] - lp.psi[j]);
    });
    const PetscReal norm = 1.0 / (lp.Q(i, qOmega) * lp.Q(i, qRho));
    PetscReal *Fi = rates + i * nv;
    for (int l = 0; l < 3; ++l) Fi[lay.iB + l] += norm * curl[l];
    if (cleaning) Fi[lay.ipsi] += norm * advpsi * psiscale;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RatesB(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  if (par.kin.flow != KinematicFlow::None && par.kin.fixed)
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return EulerianBT<decltype(k)>(par, lay, nl, lp, rates); }));
  PetscFunctionReturn(0);
}

// Resizes the B / psi / rate work arrays of a potential formulation (psi stays 0: no cleaning).
void PotentialArrays(LocalParticles &lp) {
  if ((PetscInt)lp.B.size() < 3 * lp.nloc) lp.B.resize(3 * lp.nloc);
  lp.psi.assign(lp.nloc, 0.0);
  lp.prate.assign(4 * lp.nown, 0.0);
}

// ---- vector_potential ----
void SlotsVP(const Params &par, StateLayout *lay) {
  lay->iA = lay->Add("A", 3);
  if (par.mhd.vp_gauge == VpGauge::PseudoLorenz) lay->iphi = lay->Add("phi", 1);
}

// One gather loop per owned i with the SPH difference gradient
//   G_kl = d_k A'_l = -(1/(Omega_i rho_i)) sum_j m_j (A'_i,l - A'_j,l) d_k W_ij(h_i)   (Price 2012, eq. 81 form),
// and B_i = B_ext + curl A' (B_m = eps_mkl G_kl). Ideal rates (prate: dA'/dt, then div A):
//   pseudo_lorenz: dA/dt = v x B + (v.grad)A - grad phi, the Lagrangian form of dA/dt|_x = v x B - grad phi
//                  (Stasyszyn & Elstner 2015, eqs. 5-6); with B = B_ext + curl A' this is
//                  dA'_i/dt = v^j d_i A'_j - d_i phi + (v x B_ext)_i  [v x curl A' + (v.grad)A' = v^j d_i A'_j];
//                  grad phi in the same difference form.
//   none:          the advective gauge phi = v.A' (Price 2010, MNRAS 401, 1475, sec. 2.2):
//                  dA'_i/dt = -A'_j d_i v^j + (v x B_ext)_i, d_i v^j by the same difference form.
// Fixed particles (-kinematic_particles fixed): the Eulerian rate dA'/dt|_x = dA'/dt - (v.grad)A', so the
// pseudo-Lorenz rate becomes v x (B_ext + curl A') - grad phi (Stasyszyn & Elstner 2015, eq. 5 as written).
template <class K, bool Lorenz>
PetscErrorCode FieldVPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, LocalParticles &lp) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, iA = lay.iA, iphi = lay.iphi, iv = lay.iv;
  const PetscReal *Bext = par.mhd.bg.Bext.data();
  const bool eulerian = par.kin.flow != KinematicFlow::None && par.kin.fixed;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscReal *si = &lp.S[i * nv], *Ai = si + iA, *vi = si + iv;
    const PetscReal phii = Lorenz ? si[iphi] : 0;
    PetscReal G[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, Gv[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, gphi[3] = {0, 0, 0};
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv], *Aj = sj + iA;
      const PetscReal w = lp.Q(j, qM) * F / r;
      for (int k = 0; k < 3; ++k) {
        const PetscReal wk = w * dx[k];
        for (int l = 0; l < 3; ++l) G[k][l] += wk * (Ai[l] - Aj[l]);
        if constexpr (Lorenz) gphi[k] += wk * (phii - sj[iphi]);
        else
          for (int l = 0; l < 3; ++l) Gv[k][l] += wk * (vi[l] - sj[iv + l]);
      }
    });
    const PetscReal norm = -1.0 / (lp.Q(i, qOmega) * lp.Q(i, qRho));
    for (int k = 0; k < 3; ++k) {
      gphi[k] *= norm;
      for (int l = 0; l < 3; ++l) {
        G[k][l] *= norm;
        Gv[k][l] *= norm;
      }
    }
    PetscReal *B = &lp.B[3 * i], vxB[3];
    B[0] = Bext[0] + G[1][2] - G[2][1];
    B[1] = Bext[1] + G[2][0] - G[0][2];
    B[2] = Bext[2] + G[0][1] - G[1][0];
    Cross(vi, Bext, vxB);
    PetscReal *rt = &lp.prate[4 * i];
    for (int l = 0; l < 3; ++l) {
      PetscReal s = vxB[l];
      for (int j = 0; j < 3; ++j) s += (Lorenz ? vi[j] * G[l][j] : -Ai[j] * Gv[l][j]) - (eulerian ? vi[j] * G[j][l] : 0.0);
      rt[l] = s - gphi[l];
    }
    rt[3] = G[0][0] + G[1][1] + G[2][2];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FieldVP(const Params &par, const StateLayout &lay, const NeighbourList &nl, LocalParticles &lp) {
  PetscFunctionBegin;
  PotentialArrays(lp);
  const bool lorenz = par.mhd.vp_gauge == VpGauge::PseudoLorenz;
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) {
    return lorenz ? FieldVPT<decltype(k), true>(par, lay, nl, lp) : FieldVPT<decltype(k), false>(par, lay, nl, lp);
  }));
  PetscFunctionReturn(0);
}

// -mhd_ar on the vector potential: the artificial resistivity of the B scheme (Price et al. 2018, eq. 182) acting on A'
// (eta_art Laplacian A is the Coulomb-gauge form of eta_art Laplacian B), in gather form,
//   dA'_i/dt += (rho_i/2) alpha_B,i sum_j m_j v_sig,B (A'_i - A'_j) F_i/(Omega_i rhobar_ij^2),
// with its Ohmic heating from B = curl A,
//   du_i/dt -= (alpha_B,i/(4 mu0)) sum_j m_j v_sig,B |B_i - B_j|^2 F_i/(Omega_i rhobar_ij^2),
// v_sig,B = |v_ij x r_hat|, F_i = dW/dr(h_i) <= 0. alpha_B,i = -mhd_ar_alpha (const) or the Tricco & Price (2013)
// switch min(h_i |grad B|_i/|B_i|, -mhd_ar_alpha) (tp13) with grad B by the difference gradient of B = curl A.
template <class K>
PetscErrorCode DissipationVPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, iA = lay.iA, iv = lay.iv, iu = lay.iu;
  const bool tp13 = par.mhd.ar == ArSwitch::TP13, heat = par.eos == Eos::Adiabatic && iu >= 0;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *si = &lp.S[i * nv], *Bi = lp.Bv(i), rhoi = lp.Q(i, qRho), Oi = lp.Q(i, qOmega);
    PetscReal sA[3] = {0, 0, 0}, sheat = 0, gB[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv], *Bj = lp.Bv(j);
      const PetscReal dv[3] = {si[iv] - sj[iv], si[iv + 1] - sj[iv + 1], si[iv + 2] - sj[iv + 2]};
      PetscReal c[3], dB[3] = {Bi[0] - Bj[0], Bi[1] - Bj[1], Bi[2] - Bj[2]};
      Cross(dv, dx, c);
      const PetscReal vsig = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / r;
      const PetscReal rhobar = 0.5 * (rhoi + lp.Q(j, qRho));
      const PetscReal w = lp.Q(j, qM) * vsig * F / (Oi * rhobar * rhobar);
      for (int l = 0; l < 3; ++l) sA[l] += w * (si[iA + l] - sj[iA + l]);
      sheat += w * (dB[0] * dB[0] + dB[1] * dB[1] + dB[2] * dB[2]);
      if (tp13) {
        const PetscReal g = lp.Q(j, qM) * F / r;
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) gB[k][l] += g * dx[k] * dB[l];
      }
    });
    PetscReal alphaB = par.mhd.ar_alpha;
    if (tp13) {
      PetscReal g2 = 0;
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < 3; ++l) g2 += gB[k][l] * gB[k][l];
      const PetscReal Bmag = std::sqrt(Bi[0] * Bi[0] + Bi[1] * Bi[1] + Bi[2] * Bi[2]);
      if (Bmag > 0) alphaB = std::min(alphaB, lp.Q(i, qH) * std::sqrt(g2) / (Oi * rhoi * Bmag));
    }
    PetscReal *Fi = rates + i * nv;
    for (int l = 0; l < 3; ++l) Fi[iA + l] += 0.5 * rhoi * alphaB * sA[l];
    if (heat) Fi[iu] -= 0.25 * alphaB * sheat / par.mhd.mu0;
  }
  PetscFunctionReturn(0);
}

// dA'/dt from prate; pseudo-Lorenz gauge d phi/dt = -(c_h^2 div A + c_h phi/h) (Stasyszyn & Elstner 2015, eq. 7);
// then the artificial resistivity of -mhd_ar.
PetscErrorCode RatesVP(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  const PetscReal ch = lp.ch;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    PetscReal *Fi = rates + i * lay.nvar;
    if (lp.Q(i, qFlag) != 0) continue;
    for (int d = 0; d < 3; ++d) Fi[lay.iA + d] = lp.prate[4 * i + d];
    if (lay.iphi >= 0) Fi[lay.iphi] = -(ch * ch * lp.prate[4 * i + 3] + ch * lp.S[i * lay.nvar + lay.iphi] / lp.Q(i, qH));
  }
  if (par.mhd.ar != ArSwitch::None)
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return DissipationVPT<decltype(k)>(par, lay, nl, lp, rates); }));
  PetscFunctionReturn(0);
}

// ---- euler_potentials ----
void SlotsEP(const Params &, StateLayout *lay) {
  lay->iealpha = lay->Add("alpha_euler", 1);
  lay->iebeta = lay->Add("beta_euler", 1);
}

// grad alpha_i = G_alpha - (1/(Omega_i rho_i)) sum_j m_j (alpha'_i - alpha'_j) grad_i W_ij(h_i): the standard SPH
// difference gradient of the periodic part plus the exact uniform part (likewise beta);
// B_i = grad alpha_i x grad beta_i (Price & Bate 2007, eq. 8). Ideal rates d alpha/dt = d beta/dt = 0, i.e.
// d alpha'/dt = -G_alpha.v, d beta'/dt = -G_beta.v; with fixed particles (-kinematic_particles fixed) the
// Eulerian advection d alpha/dt|_x = -v.grad alpha, i.e. d alpha'/dt = -v.grad alpha_i (likewise beta).
template <class K>
PetscErrorCode FieldEPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, LocalParticles &lp) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, ia = lay.iealpha, ib = lay.iebeta;
  const PotentialBackground &bg = par.mhd.bg;
  const bool eulerian = par.kin.flow != KinematicFlow::None && par.kin.fixed;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscReal *si = &lp.S[i * nv], *vi = si + lay.iv;
    PetscReal ga[3] = {0, 0, 0}, gb[3] = {0, 0, 0};
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv];
      const PetscReal w = lp.Q(j, qM) * F / r, da = si[ia] - sj[ia], db = si[ib] - sj[ib];
      for (int k = 0; k < 3; ++k) {
        ga[k] += w * dx[k] * da;
        gb[k] += w * dx[k] * db;
      }
    });
    const PetscReal norm = -1.0 / (lp.Q(i, qOmega) * lp.Q(i, qRho));
    for (int k = 0; k < 3; ++k) {
      ga[k] = bg.Galpha[k] + norm * ga[k];
      gb[k] = bg.Gbeta[k] + norm * gb[k];
    }
    Cross(ga, gb, &lp.B[3 * i]);
    PetscReal *rt = &lp.prate[4 * i];
    rt[0] = rt[1] = 0;
    for (int k = 0; k < 3; ++k) {
      rt[0] -= (eulerian ? ga[k] : bg.Galpha[k]) * vi[k];
      rt[1] -= (eulerian ? gb[k] : bg.Gbeta[k]) * vi[k];
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode FieldEP(const Params &par, const StateLayout &lay, const NeighbourList &nl, LocalParticles &lp) {
  PetscFunctionBegin;
  PotentialArrays(lp);
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return FieldEPT<decltype(k)>(par, lay, nl, lp); }));
  PetscFunctionReturn(0);
}

// -mhd_ep_diss alpha_B: artificial dissipation of the periodic parts, the scalar analogue of the artificial
// resistivity (Price & Bate 2007, eq. 30; Price et al. 2018, eq. 182) in gather form:
//   d alpha'_i/dt += (rho_i/2) sum_j m_j alpha_B v_sig,B (alpha'_i - alpha'_j) F_i/(Omega_i rhobar_ij^2),
// v_sig,B = |v_ij x r_hat|, F_i = dW/dr(h_i) <= 0 (likewise beta'). It vanishes in a uniform flow.
template <class K>
PetscErrorCode DissipationEPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                              PetscReal *rates) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, ia = lay.iealpha, ib = lay.iebeta, iv = lay.iv;
  const PetscReal aB = par.mhd.ep_diss;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *si = &lp.S[i * nv], rhoi = lp.Q(i, qRho), Oi = lp.Q(i, qOmega);
    PetscReal sa = 0, sb = 0;
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv];
      const PetscReal dv[3] = {si[iv] - sj[iv], si[iv + 1] - sj[iv + 1], si[iv + 2] - sj[iv + 2]};
      PetscReal c[3];
      Cross(dv, dx, c);
      const PetscReal vsig = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / r;
      const PetscReal rhobar = 0.5 * (rhoi + lp.Q(j, qRho));
      const PetscReal w = lp.Q(j, qM) * aB * vsig * F / (Oi * rhobar * rhobar);
      sa += w * (si[ia] - sj[ia]);
      sb += w * (si[ib] - sj[ib]);
    });
    rates[i * nv + ia] += 0.5 * rhoi * sa;
    rates[i * nv + ib] += 0.5 * rhoi * sb;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RatesEP(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    rates[i * lay.nvar + lay.iealpha] = lp.prate[4 * i];
    rates[i * lay.nvar + lay.iebeta] = lp.prate[4 * i + 1];
  }
  if (par.mhd.ep_diss > 0)
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return DissipationEPT<decltype(k)>(par, lay, nl, lp, rates); }));
  PetscFunctionReturn(0);
}

}  // namespace

const char *const kFormulationNames[3] = {"b", "vector_potential", "euler_potentials"};
const FormulationOps kFormulations[3] = {{kFormulationNames[0], SlotsB, FieldB, RatesB},
                                         {kFormulationNames[1], SlotsVP, FieldVP, RatesVP},
                                         {kFormulationNames[2], SlotsEP, FieldEP, RatesEP}};

void MhdFullVectorPotential(const PotentialBackground &bg, const PetscReal x[3], const PetscReal Ap[3], PetscReal A[3]) {
  PetscReal c[3];
  Cross(bg.Bext.data(), x, c);  // curl((B_ext x x)/2) = B_ext
  for (int d = 0; d < 3; ++d) A[d] = 0.5 * c[d] + Ap[d];
}

PetscReal MhdFullEulerPotential(const std::array<PetscReal, 3> &G, const PetscReal x[3], PetscReal periodic) {
  return G[0] * x[0] + G[1] * x[1] + G[2] * x[2] + periodic;
}

}  // namespace spmhd
