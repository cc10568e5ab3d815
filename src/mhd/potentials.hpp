// The magnetic-field formulations chosen with -mhd_formulation: each is a unit that registers its
// state slots, builds B on the owned particles after the density pass (the force pass then uses it
// in the Maxwell stress) and writes the rates of its own slots after the force pass.
//   b                 B itself; the force pass integrates the induction equation (mhd.cpp, force.cpp).
//   vector_potential  B = B_ext + curl A' (Stasyszyn & Elstner 2015, J. Comput. Phys. 282, 148; Price 2010,
//                     MNRAS 401, 1475), with the gauge of -mhd_vp_gauge.
//   euler_potentials  B = grad alpha x grad beta, d alpha/dt = d beta/dt = 0 (Price & Bate 2007, MNRAS 377,
//                     77; Rosswog & Price 2007, MNRAS 379, 915).
// The periodic parts A', alpha', beta' are integrated; the uniform parts are in par.mhd.bg.
#pragma once
#include "sph/local.hpp"

namespace spmhd {

struct FormulationOps {
  const char *name;
  void (*slots)(const Params &par, StateLayout *lay);
  // B of the owned particles (lp.Bv: into lp.B, or for the direct-B formulation its state slot,
  // lp.iBS), and the ideal rates into lp.prate.
  PetscErrorCode (*field)(const Params &par, const StateLayout &lay, const NeighbourList &nl, LocalParticles &lp);
  // After the force pass (ghost densities known): the rates of the formulation's slots.
  PetscErrorCode (*rates)(const Params &par, const StateLayout &lay, const NeighbourList &nl, const LocalParticles &lp,
                          PetscReal *rates);
};

// Indexed by Formulation; the names are the values of -mhd_formulation.
extern const FormulationOps kFormulations[3];
extern const char *const kFormulationNames[3];
inline const FormulationOps &MhdFormulation(const Params &par) { return kFormulations[(int)par.mhd.formulation]; }

// Full potentials at position x from the integrated periodic parts (for output):
// A = (B_ext x x)/2 + A', alpha = G_alpha.x + alpha', beta = G_beta.x + beta'.
void MhdFullVectorPotential(const PotentialBackground &bg, const PetscReal x[3], const PetscReal Ap[3], PetscReal A[3]);
PetscReal MhdFullEulerPotential(const std::array<PetscReal, 3> &G, const PetscReal x[3], PetscReal periodic);

}  // namespace spmhd
