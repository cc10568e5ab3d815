#include "sph/force.hpp"

#include <cmath>

namespace spmhd {

namespace {

template <class K>
PetscErrorCode ForcePassT(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscReal *rates, ForceResult *res) {
  PetscFunctionBegin;
  const int dim = (int)par.dim;
  const PetscReal sigma = K::sigma(dim), R2 = K::radius * K::radius;
  const PetscInt nvar = lay.nvar, iu = lay.iu;
  const bool adiabatic = par.eos == Eos::Adiabatic;
  const PetscReal beta = par.av_beta, alpha_u = par.ac_alpha;
  const PetscInt *nb = nl.Data();
  ForceResult r;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    PetscReal *Fi = rates + i * nvar;
    for (PetscInt k = 0; k < nvar; ++k) Fi[k] = 0;
    if (lp.Q(i, qFlag) != 0) continue;  // fixed boundary particle
    const PetscReal *xi = lp.X(i), *vi = xi + 3;
    const PetscReal hi = lp.Q(i, qH), rhoi = lp.Q(i, qRho), Pi = lp.Q(i, qP), ci = lp.Q(i, qCs);
    const PetscReal alphai = lp.Q(i, qAlpha), ui = adiabatic ? xi[iu] : 0;
    const PetscReal hinvi = 1.0 / hi, faci = sigma * IntPow(hinvi, dim + 1);
    const PetscReal rhoOi = 1.0 / (lp.Q(i, qOmega) * rhoi);
    PetscReal a[3] = {0, 0, 0}, du = 0, vsigmax = ci;
    for (PetscInt k = nl.Begin(i); k < nl.End(i); ++k) {
      const PetscInt j = nb[k];
      const PetscReal *xj = lp.X(j), *vj = xj + 3;
      const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      PetscReal r2 = 0;
      for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
      const PetscReal hj = lp.Q(j, qH);
      const bool in_i = r2 < R2 * hi * hi, in_j = r2 < R2 * hj * hj;
      if (!(in_i || in_j) || r2 == 0) continue;
      const PetscReal rr = std::sqrt(r2), rinv = 1.0 / rr;
      const PetscReal hinvj = 1.0 / hj;
      // F = dW/dr (<= 0) at h_i and at h_j
      const PetscReal Fwi = in_i ? faci * K::df(rr * hinvi) : 0.0;
      const PetscReal Fwj = in_j ? sigma * IntPow(hinvj, dim + 1) * K::df(rr * hinvj) : 0.0;
      const PetscReal mj = lp.Q(j, qM), rhoj = lp.Q(j, qRho), Pj = lp.Q(j, qP), cj = lp.Q(j, qCs);
      const PetscReal rhoOj = 1.0 / (lp.Q(j, qOmega) * rhoj);
      const PetscReal vdotr = ((vi[0] - vj[0]) * dx[0] + (vi[1] - vj[1]) * dx[1] + (vi[2] - vj[2]) * dx[2]) * rinv;
      PetscReal qi = 0, qj = 0;
      if (vdotr < 0) {
        qi = -0.5 * rhoi * alphai * (ci + beta * -vdotr) * vdotr;
        qj = -0.5 * rhoj * lp.Q(j, qAlpha) * (cj + beta * -vdotr) * vdotr;
      }
      vsigmax = std::max(vsigmax, 0.5 * (ci + cj) + (vdotr < 0 ? beta * -vdotr : 0.0));
      const PetscReal pi_ = (Pi + qi) * rhoOi / rhoi, pj_ = (Pj + qj) * rhoOj / rhoj;
      const PetscReal fpair = mj * (pi_ * Fwi + pj_ * Fwj) * rinv;
      for (int d = 0; d < 3; ++d) a[d] -= fpair * dx[d];
      if (adiabatic) {
        du += mj * pi_ * vdotr * Fwi;
        if (alpha_u > 0) {
          const PetscReal vsigu = std::sqrt(std::fabs(Pi - Pj) * 2.0 / (rhoi + rhoj));
          du += mj * alpha_u * vsigu * (ui - xj[iu]) * 0.5 * (Fwi * rhoOi + Fwj * rhoOj);
        }
      }
    }
    for (int d = 0; d < 3; ++d) {
      Fi[lay.ix + d] = vi[d];
      Fi[lay.iv + d] = (d < dim) ? a[d] : 0.0;
    }
    if (adiabatic) Fi[iu] = du;
    r.dt_courant = std::min(r.dt_courant, par.cfl * hi / vsigmax);
    const PetscReal amag = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (amag > 0) r.dt_force = std::min(r.dt_force, par.cforce * std::sqrt(hi / amag));
  }
  *res = r;
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode ForcePass(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                         PetscReal *rates, ForceResult *res) {
  PetscFunctionBegin;
  PetscCall(kernels::Dispatch(par.kernel, [&](auto k) { return ForcePassT<decltype(k)>(par, lay, nl, lp, rates, res); }));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
