// Physical (Ohmic) resistivity: eta Laplacian(B) in the Brookshaw (1985, PASA 6, 207) form that
// Price (2012, J. Comput. Phys. 231, 759, sec. 5) and Phantom (Wurster et al. 2014) use for
// diffusion terms, symmetrised so that the heating balances the magnetic energy lost:
//   dB_i/dt = sum_j c_ij (B_i - B_j),   c_ij = m_j (eta_i + eta_j) Fbar_ij / (rho_j r_ij)  (<= 0),
//   Fbar_ij = (F_ij(h_i)/Omega_i + F_ij(h_j)/Omega_j)/2,  F = dW/dr,
//   du_i/dt = -sum_j c_ij |B_i - B_j|^2 / (2 mu0 rho_i).
// For constant eta the first is 2 eta sum_j (m_j/rho_j)(B_i - B_j) Fbar/r (the Brookshaw Laplacian).
// The same coefficients give the explicit rates and the assembled matrix of the implicit solve, so
// both paths discretise one operator. With -mhd_induction b_over_rho the unknown is y = B/rho and
// dy_i/dt = (1/rho_i) sum_j c_ij (rho_i y_i - rho_j y_j). Boundary particles (flag != 0) keep B.
#pragma once
#include <petscmat.h>

#include "sph/local.hpp"

namespace spmhd {

// eta(x) for n particles (positions with stride 3) from a coupling code; fills eta[n].
using EtaFunction = PetscErrorCode (*)(void *ctx, PetscInt n, const PetscReal *x, PetscReal *eta);

// How the Ohmic term enters the time integration (chosen from -mhd_eta_implicit and the integrator).
struct ResistScheme {
  PetscBool on = PETSC_FALSE;          // eta > 0 or an eta(x) callback
  PetscBool rhs_diffuse = PETSC_FALSE; // eta Laplacian(B) in the (explicit) RHS
  PetscBool rhs_heat = PETSC_FALSE;    // Ohmic heating in the (explicit) RHS
  PetscBool dt_limit = PETSC_FALSE;    // dt < -mhd_eta_cfl h^2/eta
  PetscBool split = PETSC_FALSE;       // implicit substep (-mhd_eta_split) after each explicit step
  PetscBool imex = PETSC_FALSE;        // implicit part of TS ARKIMEX or ARKODE (IFunction / fi)
};

// qEta of owned particles: the constant -mhd_eta, or fn(x) when a coupling code set one.
PetscErrorCode OhmicFillEta(const Params &par, EtaFunction fn, void *ctx, LocalParticles &lp);
// Adds the Ohmic rates of owned particles to `rates` (nown * nvar): the diffusion of the B slot
// (of the A slot, eta Laplacian A, with -mhd_formulation vector_potential) when `diffuse`, the heating of u when `heat`. *dt_eta = min_i cfl h_i^2 / eta_i (the explicit limit).
PetscErrorCode OhmicRates(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscBool diffuse, PetscBool heat, PetscReal *rates, PetscReal *dt_eta);
// du_i/dt of the heating for a given physical field B (nloc * 3, owned + ghosts) into du (nown).
PetscErrorCode OhmicHeating(const Params &par, const NeighbourList &nl, const LocalParticles &lp, const PetscReal *B,
                            PetscReal *du);
// A = a I - b L on the whole packed state (nown * nvar rows here), L the Ohmic operator acting on
// the B slot (the A' slot with the vector potential; zero elsewhere). gbase[i] (nloc): global index of particle i's first state row.
// Rebuilds the sparsity (COO) pattern from the current neighbour list.
PetscErrorCode OhmicAssemble(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                             const PetscReal *gbase, PetscReal a, PetscReal b, Mat A);

}  // namespace spmhd
