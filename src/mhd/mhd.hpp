// Ideal SPMHD units outside the force loop: packed-state slots, B and psi on owned + ghost
// particles, fast signal speeds, the cleaning speed, div B / curl B estimates and kernel smoothing
// of B. The MHD pair terms live in the force pass (sph/force.cpp); the Tricco & Price (2013)
// resistivity switch is computed in the density pass (sph/density.cpp).
#pragma once
#include "sph/local.hpp"

namespace spmhd {

// Registers the slots of -mhd_formulation: "B" (or "B_over_rho") and, with cleaning, "psi" (or
// "psi_over_ch"); "A" and "phi"; or "alpha_euler" and "beta_euler" (mhd/potentials.hpp).
void MhdRegisterSlots(const Params &par, StateLayout *lay);
// B (physical) of particles [begin, end): read in place from the state slot (lp.iBS), or with
// b_over_rho rho times the slot into lp.B; and psi (physical: c_h psi/c_h for constrained
// cleaning) given lp.ch.
void MhdFillFields(const Params &par, const StateLayout &lay, PetscInt begin, PetscInt end, LocalParticles &lp);
// Fast magnetosonic speed sqrt(c^2 + B^2/(mu0 rho)) into qVsig for owned particles.
void MhdSignalSpeeds(const Params &par, LocalParticles &lp);
// div B_i = -(1/(Omega_i rho_i)) sum_j m_j (B_i - B_j).grad_i W_ij(h_i), curl B likewise (owned).
PetscErrorCode MhdDivCurlB(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscReal *divB,
                           PetscReal *curlB);
// <B>_i = sum_j B_j (m_j/rho_j) W_ij / sum_j (m_j/rho_j) W_ij over the neighbours and self (owned).
PetscErrorCode MhdSmoothB(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscReal *Bsmooth);
// The cleaning speed for this evaluation: ch_factor * max_i fast speed (global).
PetscErrorCode MhdCleaningSpeed(MPI_Comm comm, const Params &par, LocalParticles &lp);
// psi decay rate sigma (default 0.3 in 1D/2D, 1.0 in 3D after Tricco & Price 2012).
inline PetscReal MhdCleanSigma(const Params &par) {
  return par.mhd.sigma >= 0 ? par.mhd.sigma : (par.dim == 3 ? 1.0 : 0.3);
}

}  // namespace spmhd
