#include "resistivity/ohmic.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace spmhd {

namespace {

// Calls pair(j, c_ij) for every neighbour j of owned particle i within either support, with
// c_ij = m_j (eta_i + eta_j) Fbar_ij / (rho_j r_ij) (see ohmic.hpp).
template <class K, class Pair>
inline void Couplings(int dim, const NeighbourList &nl, const LocalParticles &lp, PetscInt i, Pair &&pair) {
  const PetscReal sigma = K::sigma(dim), R2 = K::radius * K::radius;
  const PetscReal *xi = lp.X(i);
  const PetscReal hi = lp.Q(i, qH), hinvi = 1.0 / hi, faci = sigma * IntPow(hinvi, dim + 1);
  const PetscReal Oinvi = 1.0 / lp.Q(i, qOmega), etai = lp.Q(i, qEta);
  nl.ForEach(i, [&](PetscInt j) {
    const PetscReal *xj = lp.X(j);
    PetscReal r2 = 0;
    for (int d = 0; d < dim; ++d) r2 += (xi[d] - xj[d]) * (xi[d] - xj[d]);
    const PetscReal hj = lp.Q(j, qH);
    const bool in_i = r2 < R2 * hi * hi, in_j = r2 < R2 * hj * hj;
    if (!(in_i || in_j) || r2 == 0) return;
    const PetscReal rr = std::sqrt(r2), hinvj = 1.0 / hj;
    const PetscReal Fwi = in_i ? faci * K::df(rr * hinvi) : 0.0;
    const PetscReal Fwj = in_j ? sigma * IntPow(hinvj, dim + 1) * K::df(rr * hinvj) : 0.0;
    const PetscReal Fbar = 0.5 * (Fwi * Oinvi + Fwj / lp.Q(j, qOmega));
    const PetscReal c = lp.Q(j, qM) * (etai + lp.Q(j, qEta)) * Fbar / (lp.Q(j, qRho) * rr);
    if (c != 0) pair(j, c);
  });
}

// Scale s_i between the integrated field and B: rho_i for b_over_rho, else 1.
inline PetscReal FieldScale(const Params &par, const LocalParticles &lp, PetscInt i) {
  return par.mhd.induction == Induction::BOverRho ? lp.Q(i, qRho) : 1.0;
}

template <class K>
PetscErrorCode RatesT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                      PetscBool diffuse, PetscBool heat, PetscReal *rates, PetscReal *dt_eta) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscInt nvar = lay.nvar;
  const bool heating = heat && lay.iu >= 0;
  // The diffused field: B (the B slot), or with -mhd_formulation vector_potential A' (the A slot):
  // dA/dt = v x B - eta J + ... = v x B + eta Laplacian(A) with eta grad(div A) absorbed in the
  // gauge (Stasyszyn & Elstner 2015, eq. 5); the heating uses B either way.
  const bool vp = lay.iA >= 0;
  const PetscInt slot = vp ? lay.iA : lay.iB;
  auto field = [&](PetscInt j) { return vp ? &lp.S[j * nvar + lay.iA] : lp.Bv(j); };
  PetscReal dtmin = PETSC_MAX_REAL;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *Bi = lp.Bv(i), *fi = field(i);
    PetscReal dB[3] = {0, 0, 0}, q = 0;
    Couplings<K>(dim, nl, lp, i, [&](PetscInt j, PetscReal c) {
      const PetscReal *Bj = lp.Bv(j), *fj = field(j);
      PetscReal e2 = 0;
      for (int d = 0; d < 3; ++d) {
        const PetscReal e = Bi[d] - Bj[d];
        dB[d] += c * (fi[d] - fj[d]);
        e2 += e * e;
      }
      q += c * e2;
    });
    PetscReal *Fi = rates + i * nvar;
    if (diffuse) {
      const PetscReal sinv = 1.0 / FieldScale(par, lp, i);
      for (int d = 0; d < 3; ++d) Fi[slot + d] += sinv * dB[d];
    }
    if (heating) Fi[lay.iu] -= q / (2 * par.mhd.mu0 * lp.Q(i, qRho));
    const PetscReal eta = lp.Q(i, qEta), h = lp.Q(i, qH);
    if (eta > 0) dtmin = std::min(dtmin, par.mhd.resist.cfl * h * h / eta);
  }
  *dt_eta = dtmin;
  PetscFunctionReturn(0);
}

template <class K>
PetscErrorCode HeatingT(const Params &par, const NeighbourList &nl, const LocalParticles &lp, const PetscReal *B, PetscReal *du) {
  PetscFunctionBegin;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    du[i] = 0;
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal *Bi = B + 3 * i;
    PetscReal q = 0;
    Couplings<K>((int)par.dim, nl, lp, i, [&](PetscInt j, PetscReal c) {
      const PetscReal *Bj = B + 3 * j;
      q += c * ((Bi[0] - Bj[0]) * (Bi[0] - Bj[0]) + (Bi[1] - Bj[1]) * (Bi[1] - Bj[1]) + (Bi[2] - Bj[2]) * (Bi[2] - Bj[2]));
    });
    du[i] = -q / (2 * par.mhd.mu0 * lp.Q(i, qRho));
  }
  PetscFunctionReturn(0);
}

template <class K>
PetscErrorCode AssembleT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                         const PetscReal *gbase, PetscReal a, PetscReal b, Mat A) {
  PetscFunctionBegin;
  // The diffused slot: B, or A' with the vector potential (as in the explicit rates).
  const PetscInt nvar = lay.nvar, iB = lay.iA >= 0 ? lay.iA : lay.iB;
  std::vector<PetscInt> rows, cols;
  std::vector<PetscScalar> vals;
  rows.reserve(lp.nown * nvar + 3 * (size_t)nl.NumPairs());
  cols.reserve(rows.capacity());
  vals.reserve(rows.capacity());
  auto push = [&](PetscInt r, PetscInt c, PetscScalar v) {
    rows.push_back(r);
    cols.push_back(c);
    vals.push_back(v);
  };
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscInt gi = (PetscInt)gbase[i];
    PetscReal Lii = 0;
    if (lp.Q(i, qFlag) == 0) {
      const PetscReal sinv = 1.0 / FieldScale(par, lp, i);
      Couplings<K>((int)par.dim, nl, lp, i, [&](PetscInt j, PetscReal c) {
        const PetscInt gj = (PetscInt)gbase[j];
        const PetscReal v = b * c * FieldScale(par, lp, j) * sinv;  // -b L_ij, L_ij = -c_ij s_j/s_i
        for (int d = 0; d < 3; ++d) push(gi + iB + d, gj + iB + d, v);
        Lii += c;
      });
    }
    for (PetscInt k = 0; k < nvar; ++k) {
      const bool Brow = k >= iB && k < iB + 3;
      push(gi + k, gi + k, Brow ? a - b * Lii : a);
    }
  }
  PetscCall(MatSetPreallocationCOO(A, (PetscCount)rows.size(), rows.data(), cols.data()));
  PetscCall(MatSetValuesCOO(A, vals.data(), INSERT_VALUES));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode OhmicFillEta(const Params &par, EtaFunction fn, void *ctx, LocalParticles &lp) {
  PetscFunctionBegin;
  if (!fn) {
    for (PetscInt i = 0; i < lp.nown; ++i) lp.Q(i, qEta) = par.mhd.resist.eta;
    PetscFunctionReturn(0);
  }
  std::vector<PetscReal> x(3 * lp.nown), eta(lp.nown);
  for (PetscInt i = 0; i < lp.nown; ++i)
    for (int d = 0; d < 3; ++d) x[3 * i + d] = lp.X(i)[d];
  PetscCall(fn(ctx, lp.nown, x.data(), eta.data()));
  for (PetscInt i = 0; i < lp.nown; ++i) {
    PetscCheck(eta[i] >= 0 && std::isfinite(eta[i]), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "resistivity callback returned eta = %g at particle %" PetscInt_FMT " (must be finite and >= 0)", (double)eta[i], i);
    lp.Q(i, qEta) = eta[i];
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OhmicRates(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscBool diffuse, PetscBool heat, PetscReal *rates, PetscReal *dt_eta) {
  PetscFunctionBegin;
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return RatesT<decltype(k)>(par, lay, nl, lp, diffuse, heat, rates, dt_eta); }));
  PetscFunctionReturn(0);
}

PetscErrorCode OhmicHeating(const Params &par, const NeighbourList &nl, const LocalParticles &lp, const PetscReal *B, PetscReal *du) {
  PetscFunctionBegin;
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return HeatingT<decltype(k)>(par, nl, lp, B, du); }));
  PetscFunctionReturn(0);
}

PetscErrorCode OhmicAssemble(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                             const PetscReal *gbase, PetscReal a, PetscReal b, Mat A) {
  PetscFunctionBegin;
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return AssembleT<decltype(k)>(par, lay, nl, lp, gbase, a, b, A); }));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
