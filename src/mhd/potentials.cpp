#include "mhd/potentials.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/tight.hpp"
#include "mhd/mhd.hpp"
#include "mhd/pairs.hpp"

namespace spmhd {

namespace {

// LocalParticles::vpx of the corrected curl (3 x 3 matrices, row-major): for the heating of the artificial resistivity,
// the first dim rows of U (the others are 0); for the variational force, U, V and G (CorrectedUV)
constexpr PetscInt kVpUVG = 27;

inline void Cross(const PetscReal a[3], const PetscReal b[3], PetscReal c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

// The Maxwell stress of the force pass along a pair, per unit weight: B (B.rhat) - |B|^2 rhat/2 (the variational
// forces take it out pair by pair).
inline void MaxwellPair(const PetscReal *B, const PetscReal rhat[3], PetscReal out[3]) {
  const PetscReal B2 = B[0] * B[0] + B[1] * B[1] + B[2] * B[2], Br = B[0] * rhat[0] + B[1] * rhat[1] + B[2] * rhat[2];
  for (int l = 0; l < 3; ++l) out[l] = B[l] * Br - 0.5 * B2 * rhat[l];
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
  lp.iBS = -1;
  if ((PetscInt)lp.B.size() < 3 * lp.nloc) ResizeTight(lp.B, 3 * lp.nloc);
  AssignTight(lp.psi, lp.nloc, 0.0);
  AssignTight(lp.prate, 4 * lp.nown, 0.0);
}

// ---- vector_potential ----
// Kernel derivatives at (r, h) for the variational force, W = sigma h^-d f(q), q = r/h:
// F = dW/dr, Frr = d^2W/dr^2, dFdh = d^2W/dr dh = -sigma h^-(d+2) ((d+1) f' + q f''),
// d2Wdh2 = sigma h^-(d+2) (d(d+1) f + 2(d+1) q f' + q^2 f'').
struct KernelDerivs {
  PetscReal F, Frr, dFdh, d2Wdh2;
};
template <class K>
inline KernelDerivs KernelAt(int dim, PetscReal r, PetscReal h) {
  const PetscReal hinv = 1.0 / h, q = r * hinv, c = K::sigma(dim) * IntPow(hinv, dim + 2);
  PetscReal f, df;
  K::fdf(q, f, df);
  const PetscReal d2 = K::d2f(q);
  return {c * h * df, c * d2, -c * ((dim + 1) * df + q * d2), c * (dim * (dim + 1) * f + 2 * (dim + 1) * q * df + q * q * d2)};
}

// -mhd_vp_force variational: the force is -grad_x of E_mag = sum_i m_i |B_i|^2/(2 mu0 rho_i) with B_i = B_ext + S_i/(Omega_i rho_i),
// S_i = sum_j m_j grad_i W_ij(h_i) x (A'_j - A'_i), rho_i, h_i = h(rho_i) and Omega_i of the grad-h density pass, and the
// variation of A' that its pseudo-Lorenz rate gives (delta A' = G delta x + delta x x B_ext, G_kl = d_k A'_l), so that
// the ideal equations conserve E_kin + E_int + E_mag up to the gauge term -grad phi (zero in 2D, where A = A_z e_z).
// Per particle, with T_i = dE/dS_i = m_i B_i/(mu0 Omega_i rho_i^2), e_i = m_i |B_i|^2/(2 mu0 rho_i),
// b_i = m_i B_i.(B_i - B_ext)/(mu0 rho_i), h' = dh/drho = -h/(d rho), h'' = h (1 + d)/(d rho)^2 along h(rho),
// Z_i = dOmega_i/drho_i = -h'' sum_j m_j dW/dh - h'^2 sum_j m_j d^2W/dh^2 (self term included):
//   dE = sum_i [T_i.dS_i - (b_i/Omega_i) dOmega_i - ((e_i + b_i)/rho_i) drho_i],
// and drho_i = (1/Omega_i) sum_j m_j F_ij rhat_ij.dx_ij collect the h terms into the coefficient
//   P_i = h' T_i.dS_i/dh_i - (b_i/Omega_i) Z_i - (e_i + b_i)/rho_i,
// which the ghosts receive with the density-pass quantities (qVpP). (Price 2010, MNRAS 401, 1475, sec. 3 derives the
// consistent force this way; the derivation here is our own, for the grad-h curl of this code.)
template <class K>
PetscReal VariationalP(const Params &par, const LocalParticles &lp, PetscInt i, const PetscReal dSdh[3], PetscReal d2wdh2) {
  const int dim = (int)par.dim;
  const PetscReal mi = lp.Q(i, qM), h = lp.Q(i, qH), rho = lp.Q(i, qRho), Om = lp.Q(i, qOmega), mu0 = par.mhd.mu0;
  const PetscReal *B = lp.Bv(i), *Bext = par.mhd.bg.Bext.data();
  const PetscReal hp = -h / (dim * rho), hpp = h * (1 + dim) / (dim * dim * rho * rho);
  const PetscReal dwdh = (Om - 1) * dim * rho / h;  // Omega = 1 - h' sum_j m_j dW/dh
  const PetscReal self = mi * K::sigma(dim) * IntPow(1.0 / h, dim + 2) * dim * (dim + 1) * K::f(0.0);
  const PetscReal Z = -hpp * dwdh - hp * hp * (d2wdh2 + self);
  PetscReal TdS = 0, B2 = 0, BBp = 0;
  for (int l = 0; l < 3; ++l) {
    TdS += B[l] * dSdh[l];
    B2 += B[l] * B[l];
    BBp += B[l] * (B[l] - Bext[l]);
  }
  TdS *= mi / (mu0 * Om * rho * rho);
  const PetscReal e = 0.5 * mi * B2 / (mu0 * rho), b = mi * BBp / (mu0 * rho);
  return hp * TdS - b / Om * Z - (e + b) / rho;
}

// T_i = dE_mag/dS_i = m_i B_i/(mu0 Omega_i rho_i^2) (E_mag depends on A' and S_i through B_i = B_ext + S_i/(Omega_i rho_i)).
inline void EnergyWeight(const Params &par, const LocalParticles &lp, PetscInt i, PetscReal t[3]) {
  const PetscReal *B = lp.Bv(i), c = lp.Q(i, qM) / (par.mhd.mu0 * lp.Q(i, qOmega) * lp.Q(i, qRho) * lp.Q(i, qRho));
  for (int l = 0; l < 3; ++l) t[l] = c * B[l];
}

// Y_p = dE_mag/dA'_p at fixed positions, from S_i = sum_j m_j grad_i W_ij(h_i) x (A'_j - A'_i):
//   Y_p = sum_j [m_p T_j x grad_j W_jp(h_j) - m_j T_p x grad_p W_pj(h_p)]
// (the continuum limit is (m_p/rho_p) curl B_p/mu0: dE = int delta A . curl B/mu0). Any rate of A' then changes the
// magnetic energy by exactly sum_p Y_p . dA'_p/dt.
template <class K>
void EnergyGradientAT(const Params &par, const NeighbourList &nl, const LocalParticles &lp, std::vector<PetscReal> &Y) {
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim);
  Y.assign(3 * lp.nown, 0.0);
  for (PetscInt p = 0; p < lp.nown; ++p) {
    if (lp.Q(p, qFlag) != 0) continue;
    const PetscReal hp = lp.Q(p, qH), mp = lp.Q(p, qM);
    PetscReal Tp[3], *Yp = &Y[3 * p];
    EnergyWeight(par, lp, p, Tp);
    SymmetricPairs<K>(par, nl, lp, p, [&](PetscInt j, PetscReal r, const PetscReal *rhat, bool in_p, bool in_j) {
      // grad_p W_pj(h_p) = F_p rhat, grad_j W_jp(h_j) = -F_j rhat: Y_p += (m_j F_p T_p + m_p F_j T_j) x (-rhat)
      PetscReal c[3] = {0, 0, 0}, t[3], yc[3];
      if (in_p) {
        const PetscReal Fp = sigma * IntPow(1.0 / hp, dim + 1) * K::df(r / hp) * lp.Q(j, qM);
        for (int l = 0; l < 3; ++l) c[l] += Fp * Tp[l];
      }
      if (in_j) {
        const PetscReal hj = lp.Q(j, qH), Fj = sigma * IntPow(1.0 / hj, dim + 1) * K::df(r / hj) * mp;
        EnergyWeight(par, lp, j, t);
        for (int l = 0; l < 3; ++l) c[l] += Fj * t[l];
      }
      const PetscReal mrhat[3] = {-rhat[0], -rhat[1], -rhat[2]};
      Cross(c, mrhat, yc);
      for (int l = 0; l < 3; ++l) Yp[l] += yc[l];
    });
  }
}

// The pair terms: dE = sum_i sum_j m_j w_ij.(dx_i - dx_j), with c_ij = (A'_j - A'_i) x T_i, H_ij the Hessian of W_ij(h_i),
//   w_ij = H_ij c_ij + [Q_i dF_ij/dh + (P_i/Omega_i) F_ij] rhat_ij,   Q_i = b_i h'_i/Omega_i,
// so that m_p dv_p/dt = -dE/dx_p = -sum_j [m_j w_pj - m_p w_jp] - Y_p.(G_p + [B_ext x]) (the last term from delta A'),
// with Y_p = dE/dA'_p = sum_j [m_p T_j x grad_j W_jp(h_j) - m_j T_p x grad_p W_pj(h_p)]. The force pass has already added
// the Maxwell stress of B = curl A; it is taken out here pair by pair.
template <class K>
PetscErrorCode VariationalForceVPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, const PetscReal *Yall,
                                   PetscReal *rates) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscInt nv = lay.nvar, iA = lay.iA, iv = lay.iv;
  const PetscReal mu0 = par.mhd.mu0, *Bext = par.mhd.bg.Bext.data();
  auto Qh = [&](PetscInt i) {  // Q_i = b_i h'_i/Omega_i
    const PetscReal *B = lp.Bv(i), rho = lp.Q(i, qRho);
    const PetscReal b = lp.Q(i, qM) * (B[0] * (B[0] - Bext[0]) + B[1] * (B[1] - Bext[1]) + B[2] * (B[2] - Bext[2])) / (mu0 * rho);
    return -b * lp.Q(i, qH) / (dim * rho * lp.Q(i, qOmega));
  };
  for (PetscInt p = 0; p < lp.nown; ++p) {
    if (lp.Q(p, qFlag) != 0) continue;
    const PetscReal *xp = lp.X(p), *Ap = xp + iA, *Bp = lp.Bv(p);
    const PetscReal hp = lp.Q(p, qH), mp = lp.Q(p, qM), Op = lp.Q(p, qOmega), rhop = lp.Q(p, qRho), Pp = lp.Q(p, qVpP), Qp = Qh(p);
    const PetscReal *Y = &Yall[3 * p];
    PetscReal Tp[3], a[3] = {0, 0, 0}, G[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    EnergyWeight(par, lp, p, Tp);
    SymmetricPairs<K>(par, nl, lp, p, [&](PetscInt j, PetscReal r, const PetscReal *rhat, bool in_p, bool in_j) {
      const PetscReal *Aj = lp.X(j) + iA, *Bj = lp.Bv(j), hj = lp.Q(j, qH), mj = lp.Q(j, qM);
      const PetscReal dA[3] = {Aj[0] - Ap[0], Aj[1] - Ap[1], Aj[2] - Ap[2]};
      // H c = (F/r) c + (Frr - F/r)(rhat.c) rhat; the Hessian is even in rhat, so the same for w_jp.
      auto Hc = [&](const KernelDerivs &kd, const PetscReal c[3], PetscReal out[3]) {
        const PetscReal rc = rhat[0] * c[0] + rhat[1] * c[1] + rhat[2] * c[2], Fr = kd.F / r;
        for (int l = 0; l < 3; ++l) out[l] = Fr * c[l] + (kd.Frr - Fr) * rc * rhat[l];
      };
      if (in_p) {  // -(m_j/m_p) w_pj, the Maxwell stress at h_p taken out, and G_p
        const KernelDerivs kd = KernelAt<K>(dim, r, hp);
        PetscReal c[3], w[3];
        Cross(dA, Tp, c);
        Hc(kd, c, w);
        const PetscReal s = Qp * kd.dFdh + Pp / Op * kd.F, wm = mj * kd.F / (Op * rhop * rhop * mu0);
        PetscReal mw[3];
        MaxwellPair(Bp, rhat, mw);
        for (int l = 0; l < 3; ++l) a[l] -= mj / mp * (w[l] + s * rhat[l]) + wm * mw[l];
        for (int kk = 0; kk < 3; ++kk)
          for (int l = 0; l < 3; ++l) G[kk][l] += mj * kd.F * rhat[kk] * dA[l];
      }
      if (in_j) {  // +w_jp with c_jp = (A'_p - A'_j) x T_j and rhat_jp = -rhat, the Maxwell stress at h_j taken out
        const KernelDerivs kd = KernelAt<K>(dim, r, hj);
        const PetscReal Oj = lp.Q(j, qOmega), rhoj = lp.Q(j, qRho);
        PetscReal Tj[3], c[3], w[3], mdA[3] = {-dA[0], -dA[1], -dA[2]};
        EnergyWeight(par, lp, j, Tj);
        Cross(mdA, Tj, c);
        Hc(kd, c, w);
        const PetscReal s = Qh(j) * kd.dFdh + lp.Q(j, qVpP) / Oj * kd.F, wm = mj * kd.F / (Oj * rhoj * rhoj * mu0);
        PetscReal mw[3];
        MaxwellPair(Bj, rhat, mw);
        for (int l = 0; l < 3; ++l) a[l] += w[l] - s * rhat[l] - wm * mw[l];
      }
    });
    // G_kl = d_k A'_l = (1/(Omega_p rho_p)) sum_j m_j (A'_j - A'_p)_l grad_k W (the field pass's difference gradient)
    PetscReal by[3];
    Cross(Bext, Y, by);
    PetscReal *Fp = rates + p * nv;
    for (int kk = 0; kk < 3; ++kk) {
      PetscReal yg = 0;
      for (int l = 0; l < 3; ++l) yg += Y[l] * G[l][kk];  // sum_l Y_l d_l A'_k
      yg /= Op * rhop;
      Fp[iv + kk] += a[kk] - (yg + by[kk]) / mp;
    }
  }
  PetscFunctionReturn(0);
}

// Inverse of the dim x dim block of the moment matrix M (zero outside it), for the corrected gradient; false when
// M is singular (a particle whose neighbours do not span the active axes).
inline bool InverseMoment(int dim, const PetscReal M[3][3], PetscReal C[3][3]) {
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) C[k][l] = 0;
  const PetscReal scale = std::fabs(M[0][0]) + std::fabs(M[1][1]) + std::fabs(M[2][2]);
  if (dim == 1) {
    C[0][0] = 1.0 / M[0][0];
    return std::fabs(M[0][0]) > 1e-12 * scale;
  }
  if (dim == 2) {
    const PetscReal det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
    C[0][0] = M[1][1] / det, C[0][1] = -M[0][1] / det, C[1][0] = -M[1][0] / det, C[1][1] = M[0][0] / det;
    return std::fabs(det) > 1e-12 * scale * scale;
  }
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {  // adjugate: C_lk = cofactor_kl / det
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3, l1 = (l + 1) % 3, l2 = (l + 2) % 3;
      C[l][k] = M[k1][l1] * M[k2][l2] - M[k1][l2] * M[k2][l1];
    }
  const PetscReal det = M[0][0] * C[0][0] + M[0][1] * C[1][0] + M[0][2] * C[2][0];
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) C[k][l] /= det;
  return std::fabs(det) > 1e-12 * scale * scale * scale;
}

// -mhd_vp_force variational with -mhd_vp_curl corrected: the force is -grad_x of E_mag = sum_i e_i, e_i = m_i |B_i|^2/(2 mu0 rho_i),
// for the corrected curl B_i = B_ext + eps:G_i, G_i = C_i R_i, C_i = M_i^-1, R_i = sum_j m_j g_ij (A'_i - A'_j)^T,
// M_i = sum_j m_j g_ij (x_i - x_j)^T, g_ij = grad_i W_ij(h_i). With T_i = m_i B_i/(mu0 rho_i) and Lambda_kl = eps_mkl T_m,
// T.dB = Lambda:dG = U:dR - V:dM with U_i = C_i^T Lambda_i, V_i = U_i G_i^T (dG = C (dR - dM G)), so
//   de_i = sum_j m_j [(H_ij c_ij - V_i^T g_ij).d(x_i - x_j) + (U_i^T g_ij).d(A'_i - A'_j)] + P_i drho_i,
//   c_ij = U_i (A'_i - A'_j) - V_i (x_i - x_j),  P_i = h'_i (U_i:K1_i - V_i:K2_i) - e_i/rho_i,
// K1 = sum_j m_j dF_ij/dh rhat (A'_i - A'_j)^T, K2 = sum_j m_j dF_ij/dh rhat (x_i - x_j)^T, h' = -h/(d rho), and
// drho_i = (1/Omega_i) sum_j m_j F_ij rhat.d(x_i - x_j) (grad-h). The ghosts receive U, V (and G) in LocalParticles::vpx.
// The derivation is ours, on the pattern of Price (2010, MNRAS 401, 1475, sec. 3) with the gradient of Bonet & Lok (1999).
// Stores the first width/3 rows of U_i (width 3 dim; returns 0) or U_i, V_i, G_i (kVpUVG; returns P_i) at out.
PetscReal CorrectedUV(const Params &par, const LocalParticles &lp, PetscInt i, const PetscReal C[3][3], const PetscReal G[3][3],
                      const PetscReal K1[3][3], const PetscReal K2[3][3], PetscInt width, PetscReal *out) {
  const PetscReal *B = lp.Bv(i), rho = lp.Q(i, qRho), m = lp.Q(i, qM), mu0 = par.mhd.mu0;
  PetscReal T[3], L[3][3], U[3][3], V[3][3];
  for (int l = 0; l < 3; ++l) T[l] = m * B[l] / (mu0 * rho);
  L[0][0] = L[1][1] = L[2][2] = 0;  // Lambda_kl = eps_mkl T_m
  L[1][2] = T[0], L[2][1] = -T[0], L[2][0] = T[1], L[0][2] = -T[1], L[0][1] = T[2], L[1][0] = -T[2];
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      U[k][l] = 0;
      for (int n = 0; n < 3; ++n) U[k][l] += C[n][k] * L[n][l];
      if (3 * k + l < width) out[3 * k + l] = U[k][l];
    }
  if (width < kVpUVG) return 0;  // (U only: the heating)
  PetscReal UK1 = 0, VK2 = 0;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) {
      V[k][l] = 0;
      for (int n = 0; n < 3; ++n) V[k][l] += U[k][n] * G[l][n];
      UK1 += U[k][l] * K1[k][l];
      VK2 += V[k][l] * K2[k][l];
      out[9 + 3 * k + l] = V[k][l], out[18 + 3 * k + l] = G[k][l];
    }
  const PetscReal e = 0.5 * (T[0] * B[0] + T[1] * B[1] + T[2] * B[2]), hp = -lp.Q(i, qH) / (par.dim * rho);
  return hp * (UK1 - VK2) - e / rho;
}

// y = X^T v for a row-major 3 x 3 X of which the first n rows are stored (the others are 0)
inline void MatTVec(const PetscReal *X, const PetscReal v[3], PetscReal y[3], int n = 3) {
  for (int l = 0; l < 3; ++l) {
    y[l] = 0;
    for (int k = 0; k < 3; ++k)
      if (k < n) y[l] += X[3 * k + l] * v[k];
  }
}
// y = X v for a row-major 3 x 3 X
inline void MatVec(const PetscReal *X, const PetscReal v[3], PetscReal y[3]) {
  for (int k = 0; k < 3; ++k) y[k] = X[3 * k] * v[0] + X[3 * k + 1] * v[1] + X[3 * k + 2] * v[2];
}

// Y_p = dE_mag/dA'_p of the corrected curl, Y_p = sum_j [m_j U_p^T g_pj - m_p U_j^T g_jp]; with g_pj = F_p(r) rhat and
// g_jp = -F_j(r) rhat (rhat = (x_p - x_j)/r): Y_p = sum_j (m_j F_p U_p^T + m_p F_j U_j^T) rhat.
template <class K>
void EnergyGradientCorrectedT(const Params &par, const NeighbourList &nl, const LocalParticles &lp, std::vector<PetscReal> &Y) {
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim);
  Y.assign(3 * lp.nown, 0.0);
  for (PetscInt p = 0; p < lp.nown; ++p) {
    if (lp.Q(p, qFlag) != 0) continue;
    const PetscReal hp = lp.Q(p, qH), mp = lp.Q(p, qM), *Up = &lp.vpx[lp.nvpx * p];
    PetscReal *Yp = &Y[3 * p];
    SymmetricPairs<K>(par, nl, lp, p, [&](PetscInt j, PetscReal r, const PetscReal *rhat, bool in_p, bool in_j) {
      PetscReal y[3];
      if (in_p) {
        const PetscReal Fp = sigma * IntPow(1.0 / hp, dim + 1) * K::df(r / hp) * lp.Q(j, qM);
        MatTVec(Up, rhat, y, dim);
        for (int l = 0; l < 3; ++l) Yp[l] += Fp * y[l];
      }
      if (in_j) {
        const PetscReal hj = lp.Q(j, qH), Fj = sigma * IntPow(1.0 / hj, dim + 1) * K::df(r / hj) * mp;
        MatTVec(&lp.vpx[lp.nvpx * j], rhat, y, dim);
        for (int l = 0; l < 3; ++l) Yp[l] += Fj * y[l];
      }
    });
  }
}

// The pair terms of the corrected curl's force: dE = sum_i sum_j m_j w_ij.(dx_i - dx_j) + sum_p Y_p.dA'_p with
//   w_ij = H_ij c_ij - V_i^T g_ij + (P_i/Omega_i) F_ij rhat_ij      (H_ij the Hessian of W_ij(h_i)),
// so m_p dv_p/dt = -sum_j [m_j w_pj - m_p w_jp] - (G_p^T Y_p + B_ext x Y_p) (delta A' = G delta x + delta x x B_ext), as for the
// difference curl above. The force pass's Maxwell stress is taken out pair by pair.
template <class K>
PetscErrorCode VariationalForceCorrectedT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                                          const PetscReal *Yall, PetscReal *rates) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscInt nv = lay.nvar, iA = lay.iA, iv = lay.iv;
  const PetscReal mu0 = par.mhd.mu0, *Bext = par.mhd.bg.Bext.data();
  for (PetscInt p = 0; p < lp.nown; ++p) {
    if (lp.Q(p, qFlag) != 0) continue;
    const PetscReal *xp = lp.X(p), *Ap = xp + iA, *Bp = lp.Bv(p), *vp = &lp.vpx[lp.nvpx * p];
    const PetscReal hp = lp.Q(p, qH), mp = lp.Q(p, qM), Op = lp.Q(p, qOmega), rhop = lp.Q(p, qRho), Pp = lp.Q(p, qVpP);
    PetscReal a[3] = {0, 0, 0};
    SymmetricPairs<K>(par, nl, lp, p, [&](PetscInt j, PetscReal r, const PetscReal *rhat, bool in_p, bool in_j) {
      const PetscReal *xj = lp.X(j), *Aj = xj + iA, *Bj = lp.Bv(j), hj = lp.Q(j, qH), mj = lp.Q(j, qM), *vj = &lp.vpx[lp.nvpx * j];
      const PetscReal dA[3] = {Ap[0] - Aj[0], Ap[1] - Aj[1], Ap[2] - Aj[2]}, dx[3] = {r * rhat[0], r * rhat[1], r * rhat[2]};
      // w = H c - F V^T rhat_ij + (P/Omega) F rhat_ij for pair (i, j), c = U (A'_i - A'_j) - V (x_i - x_j); H is even in rhat
      // and c_jp = -c of (U_j, V_j), so w_jp = -(H c_j - F_j V_j^T rhat + (P_j/Omega_j) F_j rhat).
      auto W = [&](const PetscReal *uvg, const KernelDerivs &kd, PetscReal P, PetscReal Om, PetscReal out[3]) {
        PetscReal ua[3], vx[3], c[3], vr[3];
        MatVec(uvg, dA, ua);
        MatVec(uvg + 9, dx, vx);
        MatTVec(uvg + 9, rhat, vr);
        for (int l = 0; l < 3; ++l) c[l] = ua[l] - vx[l];
        const PetscReal rc = rhat[0] * c[0] + rhat[1] * c[1] + rhat[2] * c[2], Fr = kd.F / r, s = P / Om * kd.F;
        for (int l = 0; l < 3; ++l) out[l] = Fr * c[l] + (kd.Frr - Fr) * rc * rhat[l] - kd.F * vr[l] + s * rhat[l];
      };
      if (in_p) {  // -(m_j/m_p) w_pj, and the Maxwell stress at h_p taken out
        const KernelDerivs kd = KernelAt<K>(dim, r, hp);
        PetscReal w[3];
        W(vp, kd, Pp, Op, w);
        const PetscReal wm = mj * kd.F / (Op * rhop * rhop * mu0);
        PetscReal mw[3];
        MaxwellPair(Bp, rhat, mw);
        for (int l = 0; l < 3; ++l) a[l] -= mj / mp * w[l] + wm * mw[l];
      }
      if (in_j) {  // +w_jp, and the Maxwell stress at h_j taken out
        const KernelDerivs kd = KernelAt<K>(dim, r, hj);
        const PetscReal Oj = lp.Q(j, qOmega), rhoj = lp.Q(j, qRho);
        PetscReal w[3];
        W(vj, kd, lp.Q(j, qVpP), Oj, w);
        const PetscReal wm = mj * kd.F / (Oj * rhoj * rhoj * mu0);
        PetscReal mw[3];
        MaxwellPair(Bj, rhat, mw);
        for (int l = 0; l < 3; ++l) a[l] -= w[l] + wm * mw[l];
      }
    });
    const PetscReal *Y = &Yall[3 * p];
    PetscReal by[3], gy[3];
    Cross(Bext, Y, by);
    MatTVec(vp + 18, Y, gy);  // G_p^T Y_p
    PetscReal *Fp = rates + p * nv;
    for (int k = 0; k < 3; ++k) Fp[iv + k] += a[k] - (gy[k] + by[k]) / mp;
  }
  PetscFunctionReturn(0);
}

void SlotsVP(const Params &par, StateLayout *lay) {
  lay->iA = lay->Add("A", 3);
  if (par.mhd.vp_gauge == VpGauge::PseudoLorenz) lay->iphi = lay->Add("phi", 1);
}

// One gather loop per owned i with the SPH difference gradient
//   G_kl = d_k A'_l = -(1/(Omega_i rho_i)) sum_j m_j (A'_i,l - A'_j,l) d_k W_ij(h_i)   (Price 2012, eq. 81 form),
// or, with -mhd_vp_curl corrected, the gradient that is exact for linear fields on any particle arrangement
// (Bonet & Lok 1999, Comput. Methods Appl. Mech. Engrg. 180, 97): G = M^-1 sum_j m_j grad_i W_ij (A'_i - A'_j)^T with
// the moment matrix M = sum_j m_j grad_i W_ij (x_i - x_j)^T (likewise grad phi and grad v),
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
  const bool variational = par.mhd.vp_force == VpForce::Variational, corrected = par.mhd.vp_curl == VpCurl::Corrected;
  const int dim = (int)par.dim;
  // the corrected curl's U (and V, G) for the exact heating of the artificial resistivity (and the variational force)
  lp.nvpx = !corrected ? 0 : variational ? kVpUVG : par.mhd.ar != ArSwitch::None ? 3 * dim : 0;
  ResizeTight(lp.vpx, lp.nvpx * lp.nloc);
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscReal *si = &lp.S[i * nv], *Ai = si + iA, *vi = si + iv;
    PetscReal M[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // moment matrix (-mhd_vp_curl corrected)
    const PetscReal phii = Lorenz ? si[iphi] : 0;
    PetscReal G[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, Gv[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, gphi[3] = {0, 0, 0};
    PetscReal dSdh[3] = {0, 0, 0}, d2wdh2 = 0;  // variational force: dS_i/dh_i and sum_j m_j d^2W_ij/dh^2
    PetscReal K1[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, K2[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // (corrected)
    const PetscReal hi = lp.Q(i, qH);
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv], *Aj = sj + iA;
      const PetscReal w = lp.Q(j, qM) * F / r;
      for (int k = 0; k < 3; ++k) {
        const PetscReal wk = w * dx[k];
        for (int l = 0; l < 3; ++l) G[k][l] += wk * (Ai[l] - Aj[l]);
        if (corrected)
          for (int l = 0; l < 3; ++l) M[k][l] += wk * dx[l];
        if constexpr (Lorenz) gphi[k] += wk * (phii - sj[iphi]);
        else
          for (int l = 0; l < 3; ++l) Gv[k][l] += wk * (vi[l] - sj[iv + l]);
      }
      if (variational) {
        const KernelDerivs kd = KernelAt<K>(dim, r, hi);
        const PetscReal dA[3] = {Aj[0] - Ai[0], Aj[1] - Ai[1], Aj[2] - Ai[2]}, g[3] = {dx[0] / r, dx[1] / r, dx[2] / r};
        if (corrected) {  // K1 = sum_j m_j dF/dh rhat (A'_i - A'_j)^T, K2 = sum_j m_j dF/dh rhat (x_i - x_j)^T
          const PetscReal wd = lp.Q(j, qM) * kd.dFdh;
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) K1[k][l] -= wd * g[k] * dA[l], K2[k][l] += wd * g[k] * dx[l];
        } else {
          PetscReal c[3];
          Cross(g, dA, c);
          for (int l = 0; l < 3; ++l) dSdh[l] += lp.Q(j, qM) * kd.dFdh * c[l];
          d2wdh2 += lp.Q(j, qM) * kd.d2Wdh2;
        }
      }
    });
    PetscReal C[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};  // G = C (sum above)
    if (corrected) {
      PetscCheck(InverseMoment(dim, M, C), PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED,
                 "-mhd_vp_curl corrected: singular moment matrix at a particle with %" PetscInt_FMT " neighbours (use -mhd_vp_curl difference)",
                 nl.Count(i));
    } else {
      for (int k = 0; k < 3; ++k) C[k][k] = -1.0 / (lp.Q(i, qOmega) * lp.Q(i, qRho));
    }
    {
      PetscReal Gs[3][3], Gvs[3][3], gs[3];
      for (int k = 0; k < 3; ++k) {
        gs[k] = gphi[k];
        for (int l = 0; l < 3; ++l) Gs[k][l] = G[k][l], Gvs[k][l] = Gv[k][l];
      }
      for (int k = 0; k < 3; ++k) {
        gphi[k] = 0;
        for (int l = 0; l < 3; ++l) G[k][l] = Gv[k][l] = 0;
        for (int n = 0; n < 3; ++n) {
          gphi[k] += C[k][n] * gs[n];
          for (int l = 0; l < 3; ++l) G[k][l] += C[k][n] * Gs[n][l], Gv[k][l] += C[k][n] * Gvs[n][l];
        }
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
    if (lp.nvpx > 0) {
      const PetscReal P = CorrectedUV(par, lp, i, C, G, K1, K2, lp.nvpx, &lp.vpx[lp.nvpx * i]);
      if (variational) lp.Q(i, qVpP) = P;
    } else if (variational) lp.Q(i, qVpP) = VariationalP<K>(par, lp, i, dSdh, d2wdh2);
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
// v_sig,B = |v_ij x r_hat|, F_i = dW/dr(h_i) <= 0, with the heating that returns exactly the magnetic energy it
// removes: du_i/dt = -Y_i.(dA'_i/dt)/m_i, Y_i = dE_mag/dA'_i of the curl in use (EnergyGradientAT, or with -mhd_vp_curl
// corrected EnergyGradientCorrectedT from the neighbours' U; in an evaluation of individual steps with inactive
// particles, whose U is not fresh, that of the difference curl). alpha_B,i = -mhd_ar_alpha (const) or
// the Tricco & Price (2013) switch min(h_i |grad B|_i/|B_i|, -mhd_ar_alpha) (tp13) with grad B by the difference
// gradient of B = curl A.
template <class K>
PetscErrorCode DissipationVPT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, const PetscReal *Y,
                              PetscReal *rates) {
  PetscFunctionBegin;
  const PetscInt nv = lay.nvar, iA = lay.iA, iv = lay.iv, iu = lay.iu;
  const bool tp13 = par.mhd.ar == ArSwitch::TP13, heat = par.eos == Eos::Adiabatic && iu >= 0;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *si = &lp.S[i * nv], *Bi = lp.Bv(i), rhoi = lp.Q(i, qRho), Oi = lp.Q(i, qOmega);
    PetscReal sA[3] = {0, 0, 0}, gB[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
      const PetscReal *sj = &lp.S[j * nv], *Bj = lp.Bv(j);
      const PetscReal dv[3] = {si[iv] - sj[iv], si[iv + 1] - sj[iv + 1], si[iv + 2] - sj[iv + 2]};
      PetscReal c[3];
      Cross(dv, dx, c);
      const PetscReal vsig = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / r;
      const PetscReal rhobar = 0.5 * (rhoi + lp.Q(j, qRho));
      const PetscReal w = lp.Q(j, qM) * vsig * F / (Oi * rhobar * rhobar);
      for (int l = 0; l < 3; ++l) sA[l] += w * (si[iA + l] - sj[iA + l]);
      if (tp13) {
        const PetscReal g = lp.Q(j, qM) * F / r;
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l) gB[k][l] += g * dx[k] * (Bi[l] - Bj[l]);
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
    PetscReal *Fi = rates + i * nv, dE = 0;
    for (int l = 0; l < 3; ++l) {
      const PetscReal dA = 0.5 * rhoi * alphaB * sA[l];
      Fi[iA + l] += dA;
      dE += Y[3 * i + l] * dA;
    }
    if (heat) Fi[iu] -= dE / lp.Q(i, qM);
  }
  PetscFunctionReturn(0);
}

// dA'/dt from prate; pseudo-Lorenz gauge d phi/dt = -(c_h^2 div A + c_h phi/h) (Stasyszyn & Elstner 2015, eq. 7);
// then the variational force of -mhd_vp_force variational and the artificial resistivity of -mhd_ar, both through
// Y = dE_mag/dA'.
PetscErrorCode RatesVP(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp, PetscReal *rates) {
  PetscFunctionBegin;
  const PetscReal ch = lp.ch;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    PetscReal *Fi = rates + i * lay.nvar;
    if (lp.Q(i, qFlag) != 0) continue;
    for (int d = 0; d < 3; ++d) Fi[lay.iA + d] = lp.prate[4 * i + d];
    if (lay.iphi >= 0) Fi[lay.iphi] = -(ch * ch * lp.prate[4 * i + 3] + ch * lp.S[i * lay.nvar + lay.iphi] / lp.Q(i, qH));
  }
  const bool variational = par.mhd.vp_force == VpForce::Variational, ar = par.mhd.ar != ArSwitch::None;
  if (variational || ar)
    PetscCall(kernels::Dispatch(par.kernel, [&](auto k) {
      using K = decltype(k);
      std::vector<PetscReal> Y;
      const bool corrected = lp.nvpx > 0;  // the corrected curl's U (-mhd_vp_curl corrected)
      if (corrected) EnergyGradientCorrectedT<K>(par, nl, lp, Y);
      else EnergyGradientAT<K>(par, nl, lp, Y);
      if (variational && corrected) PetscCall(VariationalForceCorrectedT<K>(par, lay, nl, lp, Y.data(), rates));
      else if (variational) PetscCall(VariationalForceVPT<K>(par, lay, nl, lp, Y.data(), rates));
      if (ar) PetscCall(DissipationVPT<K>(par, lay, nl, lp, Y.data(), rates));
      return PetscErrorCode(0);
    }));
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
