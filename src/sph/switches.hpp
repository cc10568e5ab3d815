// Artificial viscosity switches, chosen by -av_switch:
//   none: alpha_i = av_alpha;
//   mm97: d alpha_i/dt = -(alpha_i - alpha_min)/tau_i + max(-div v_i, 0)(alpha_max - alpha_i),
//         tau_i = h_i/(av_tau c_i) (Morris & Monaghan 1997, J. Comput. Phys. 136, 41), integrated;
//   cd10: alpha_loc = alpha_max h^2 A/(h^2 A + c^2), A = xi max(-d(div v)/dt, 0), xi the
//         Balsara-like limiter |div v|^2/(|div v|^2 + |curl v|^2); alpha jumps up to alpha_loc and
//         decays towards it with tau (Cullen & Dehnen 2010, MNRAS 408, 669, eqs. 13-17), per step.
#pragma once
#include "sph/local.hpp"

namespace spmhd {

// Registers the packed-state slots the switch integrates (mm97: "alpha").
void ViscosityRegisterSlots(const Params &par, StateLayout *lay);
// The alpha that the force pass uses for particle with state s and persistent aux a.
PetscReal ViscosityAlpha(const Params &par, const StateLayout &lay, const PetscReal *s, const PetscReal *a);
// Adds d alpha/dt (mm97) to the rates of owned particles.
void ViscosityRates(const Params &par, const StateLayout &lay, const LocalParticles &lp, PetscReal *rates);
// CD10 per-step update of aux alpha from the last RHS's div v, c, h, |curl v|.
void ViscosityPostStep(const Params &par, PetscInt n, PetscReal dt, const PetscReal *divv, const PetscReal *curlv,
                       const PetscReal *cs, const PetscReal *h, PetscInt naux, PetscReal *aux);
// Initial alpha for new particles (aux slot and, for mm97, the state slot).
PetscReal ViscosityInitialAlpha(const Params &par);

}  // namespace spmhd
