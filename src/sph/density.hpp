// Density and smoothing length: rho_i = sum_j m_j W(r_ij, h_i) with h_i = hfact (m_i/rho_i)^(1/dim),
// solved per particle by Newton-Raphson to a relative tolerance (bisection when Newton fails),
// the grad-h term Omega_i = 1 + h_i/(dim rho_i) sum_j m_j dW_ij/dh_i, and div v, |curl v|
// (Price 2012, J. Comput. Phys. 231, 759, sec. 3.2-3.4); with -mhd_ar tp13 also the resistivity switch
// alpha_B = h |grad B|/|B|, summed with div v and curl v once, at the converged h.
#pragma once
#include "sph/local.hpp"

namespace spmhd {

struct DensityResult {
  PetscInt max_iter = 0;      // most Newton iterations any particle needed
  PetscInt n_bisect = 0;      // particles that fell back to bisection
  PetscInt n_outgrown = 0;    // particles whose h left the neighbour list's reach
  PetscInt64 n_sums = 0;      // Newton iterations summed over the particles
};

// Updates q[qH], q[qRho], q[qOmega], q[qDivv] and curlv of owned particles in place.
// `skin`: the list holds pairs within radius*(1+skin)*max(h_build); an h beyond that is outgrown.
PetscErrorCode DensityPass(const Params &par, const StateLayout &lay, const NeighbourList &nl, PetscReal skin, LocalParticles &lp,
                           DensityResult *res);

}  // namespace spmhd
