// Hydrodynamic force and energy equations in grad-h form (Price 2012, J. Comput. Phys. 231, 759,
// eqs. 34-35 with the Omega terms) with artificial viscosity written as a pressure-like term
// q_i = -1/2 rho_i alpha_i v_sig,i (v_ij . r_hat) for approaching pairs, v_sig,i = c_i + beta |v_ij . r_hat|
// (Monaghan 1997; Price et al. 2018, PASA 35, e031, eqs. 39-41), and artificial conductivity
// du_i/dt += sum_j m_j alpha_u v_sig^u (u_i - u_j) (F_i/(Omega_i rho_i) + F_j/(Omega_j rho_j))/2 with
// v_sig^u = sqrt(|P_i - P_j| / rho_ij) (Price 2008, J. Comput. Phys. 227, 10040).
#pragma once
#include <vector>

#include "sph/local.hpp"

namespace spmhd {

// The pairs within the kernel support (r_ij < R max(h_i, h_j)) that a force pass visited, each
// once: for owned particle i, j[begin[i] .. begin[i + 1]) (the time-step limiter's pairs).
struct SupportPairs {
  std::vector<PetscInt> begin, j;
};

struct ForceResult {
  PetscReal dt_courant = PETSC_MAX_REAL;  // min_i cfl h_i / v_sig,i
  PetscReal dt_force = PETSC_MAX_REAL;    // min_i cforce sqrt(h_i / |a_i|)
  PetscInt64 npairs = 0;                  // pairs the pass took (each once; with an active set, those with an active particle; a ghost's on both ranks)
};

// rates: nown * nvar, d/dt of every slot of the packed state of owned particles.
// divB (nown, may be null): div B_i of the induction equation (-mhd_formulation b only), kept
// for the diagnostics of the evaluation. dt_each (nown, may be null): each particle's own
// min(cfl h_i / v_sig,i, cforce sqrt(h_i / |a_i|)) (individual time steps).
// uimp (nloc, may be null; individual time steps, lp.kb set): the artificial conductivity leaves
// the rates and is added here as the change of u over the step of the finer particle of each
// pair, for both (ghosts' entries to be summed into their owners'): the exchange is then equal
// and opposite, m_i du_i = -m_j du_j, which rates kicked over two different steps are not.
PetscErrorCode ForcePass(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                         PetscReal *rates, ForceResult *res, PetscReal *divB = nullptr, PetscReal *dt_each = nullptr,
                         PetscReal *uimp = nullptr, SupportPairs *pairs = nullptr);

}  // namespace spmhd
