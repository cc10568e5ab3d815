// Gather loop over the kernel neighbours of one owned particle, shared by the MHD passes outside
// the force loop (div B / curl B, smoothing, the potential formulations).
#pragma once
#include <cmath>

#include "sph/local.hpp"

namespace spmhd {

// Loops over the neighbours j of owned i inside the support of h_i, calling
// fn(j, r, dx[3], F) with F = dW/dr(r, h_i) and W(r, h_i) through the kernel K.
template <class K, class Fn>
inline void GatherPairs(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscInt i, Fn &&fn) {
  const int dim = (int)par.dim;
  const PetscReal h = lp.Q(i, qH), hinv = 1.0 / h, r2max = K::radius * K::radius * h * h;
  const PetscReal sigma = K::sigma(dim), wfac = sigma * IntPow(hinv, dim), ffac = wfac * hinv;
  const PetscReal *xi = lp.X(i);
  nl.ForEach(i, [&](PetscInt j) {
    const PetscReal *xj = lp.X(j);
    const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    PetscReal r2 = 0;
    for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
    if (r2 >= r2max || r2 == 0) return;
    const PetscReal r = std::sqrt(r2);
    PetscReal f, df;
    K::fdf(r * hinv, f, df);
    fn(j, r, dx, ffac * df, wfac * f);
  });
}

// Loops over the neighbours j of owned i inside the support of h_i or of h_j (the pairs of the force pass), calling
// fn(j, r, rhat[3], in_i, in_j) with rhat = (x_i - x_j)/r and which of the two supports holds the pair.
template <class K, class Fn>
inline void SymmetricPairs(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscInt i, Fn &&fn) {
  const int dim = (int)par.dim;
  const PetscReal R2 = K::radius * K::radius, hi = lp.Q(i, qH), *xi = lp.X(i);
  nl.ForEach(i, [&](PetscInt j) {
    const PetscReal *xj = lp.X(j), hj = lp.Q(j, qH);
    const PetscReal dx[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
    PetscReal r2 = 0;
    for (int d = 0; d < dim; ++d) r2 += dx[d] * dx[d];
    const bool in_i = r2 < R2 * hi * hi, in_j = r2 < R2 * hj * hj;
    if (!(in_i || in_j) || r2 == 0) return;
    const PetscReal r = std::sqrt(r2), rhat[3] = {dx[0] / r, dx[1] / r, dx[2] / r};
    fn(j, r, rhat, in_i, in_j);
  });
}

}  // namespace spmhd
