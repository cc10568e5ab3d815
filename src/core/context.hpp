// Shared state of one spmhd module instance: run parameters, the packed-state layout, the
// domain, the DMSwarm/DMDA pair, the halo and the per-RHS work arrays.
#pragma once
#include <petscdmda.h>
#include <petscdmswarm.h>
#include <petscts.h>

#include <array>
#include <string>
#include <vector>

#include "kernels/kernels.hpp"

namespace spmhd {

enum class Eos { Adiabatic, Isothermal };
enum class AvSwitch { None, MM97, CD10 };
enum class Induction { B, BOverRho };              // -mhd_induction: integrate B or B/rho
enum class Cleaning { None, Dedner, Constrained };  // -mhd_cleaning
enum class ArSwitch { None, Const, TP13 };          // -mhd_ar (artificial resistivity)
enum class Formulation { B, VectorPotential, EulerPotentials };  // -mhd_formulation: what carries the field
enum class VpGauge { None, PseudoLorenz };                       // -mhd_vp_gauge
enum class VpForce { Maxwell, Variational };                     // -mhd_vp_force
enum class VpCurl { Difference, Corrected };                     // -mhd_vp_curl
enum class KinematicFlow { None, Roberts };                      // -kinematic_flow

// Uniform parts of the potentials that a periodic box cannot hold in per-particle values: the
// vector potential is A = (B_ext x x)/2 + A' and the Euler potentials are alpha = G_alpha.x + alpha',
// beta = G_beta.x + beta', with A', alpha', beta' periodic (the integrated slots). Set by the setup.
struct PotentialBackground {
  std::array<PetscReal, 3> Bext{{0, 0, 0}};    // B = B_ext + curl A'
  std::array<PetscReal, 3> Galpha{{0, 0, 0}};  // grad alpha = G_alpha + grad alpha'
  std::array<PetscReal, 3> Gbeta{{0, 0, 0}};   // grad beta = G_beta + grad beta'
};

enum class EtaSplit { BackwardEuler, CrankNicolson }; // -mhd_eta_split: implicit substep after an explicit step

// Physical (Ohmic) resistivity (-mhd_eta_* options; src/resistivity/).
struct ResistParams {
  PetscReal eta = 0;                          // constant eta (a coupling code may set eta(x) instead)
  PetscReal cfl = 0.15;                       // explicit diffusive limit dt < cfl h^2 / eta
  PetscBool implicit = PETSC_FALSE;           // solve eta Laplacian(B) implicitly (KSP, -resist_ prefix)
  EtaSplit split = EtaSplit::CrankNicolson;   // substep scheme when the integrator has no implicit part
};

// Ideal SPMHD parameters (-mhd_* options; src/mhd/).
struct MhdParams {
  PetscBool on = PETSC_FALSE;
  PetscReal mu0 = 1.0;
  Induction induction = Induction::B;
  PetscBool divb_subtract = PETSC_FALSE;  // Borve et al. 2001 source-term subtraction
  PetscReal subtract_beta = 10.0;         // off above this plasma beta, full below beta/5 (0: always full)
  Cleaning cleaning = Cleaning::None;
  PetscReal ch_factor = 1.0;              // c_h = ch_factor * max fast speed
  PetscReal sigma = -1;                   // psi decay: tau = h/(sigma c_h); default per dim
  PetscBool clean_heat = PETSC_FALSE;     // deposit the energy the psi damping removes as heat
  PetscInt smooth_every = 0;              // kernel-average B every N steps (0: never)
  ArSwitch ar = ArSwitch::None;
  PetscReal ar_alpha = 1.0;               // alpha_B (const) or its cap (tp13)
  ResistParams resist;
  Formulation formulation = Formulation::B;
  VpGauge vp_gauge = VpGauge::PseudoLorenz;
  PetscBool vp_smooth = PETSC_FALSE;      // kernel-average B = curl A before the force uses it
  VpForce vp_force = VpForce::Maxwell;    // force with the vector potential: Maxwell stress, or -grad E_mag(x) of B = curl A
  VpCurl vp_curl = VpCurl::Difference;    // gradient of curl A: SPH difference form, or exact for linear fields
  PetscReal ep_diss = 0.0;                // alpha_B of the artificial dissipation of the Euler potentials
  PotentialBackground bg;
};

// Prescribed velocity field (-kinematic_flow): v(x) set at every stage, forces not applied.
struct KinematicParams {
  KinematicFlow flow = KinematicFlow::None;
  PetscReal u0 = 1.0;  // -roberts_u0
  PetscReal k = 1.0;   // -roberts_k
  PetscBool fixed = PETSC_TRUE;  // -kinematic_particles fixed: particles stay put, the field equations in Eulerian form
};

// Run parameters of the SPH core; each is a -sph_/-av_/-ac_/-eos_ option (see SetFromOptions).
struct Params {
  PetscInt dim = 3;
  kernels::Type kernel = kernels::Type::M4;
  PetscReal hfact = 1.2;
  PetscReal htol = 1e-6;      // relative tolerance of the h-rho Newton-Raphson iteration
  PetscReal cfl = 0.3;        // Courant factor: dt < cfl h / v_sig
  PetscReal cforce = 0.25;    // force criterion: dt < cforce sqrt(h/|a|)
  PetscReal skin = 0.1;       // neighbour-list radius = radius * h * (1 + skin)
  Eos eos = Eos::Adiabatic;
  PetscReal gamma = 5.0 / 3.0;
  PetscReal cs_iso = 1.0;     // isothermal sound speed
  AvSwitch av_switch = AvSwitch::None;
  PetscReal av_alpha = 1.0;     // alpha (none) or alpha_max (switches)
  PetscReal av_alpha_min = 0.0; // floor of the switches
  PetscReal av_beta = 2.0;      // v_sig = c_i + c_j - beta w_ij style quadratic term
  PetscReal av_tau = 0.1;       // decay: tau = h / (av_tau * c)   (Morris & Monaghan 1997)
  PetscReal ac_alpha = 1.0;     // artificial conductivity (Price 2008)
  MhdParams mhd;
  KinematicParams kin;
};

// Persistent non-integrated per-particle fields (migrate with the particle, go to restart).
// aDlnhDt, aTh: d ln h/dt = div v/dim at the evaluation (time aTh) that left aH, for the next h guess;
// aDlnhDtPrev, aThPrev: the same at the evaluation before (the guess's second-order term).
// Individual time steps (integrators/block_leapfrog.hpp) only, slots kNauxCore and on: aRho, aOmega,
// aAlphaB, the density-pass results of the last evaluation (what an inactive particle shows its
// neighbours); aDtLim, the particle's own step limit from that evaluation; aDtBin, the step of its
// time-step bin; with a potential formulation also aBlast (3), B = curl A or grad alpha x grad beta
// of that evaluation. The field holds StateLayout::naux values per particle: kNaux with individual
// steps (kNauxPot with a potential formulation), kNauxCore without (40 bytes per particle less).
enum Aux : int { aH = 0, aAlphaCD, aDivvPrev, aAlphaLoc, aDlnhDt, aTh, aDlnhDtPrev, aThPrev, kNauxCore,
                 aRho = kNauxCore, aOmega, aAlphaB, aDtLim, aDtBin, kNaux,
                 aBlast = kNaux, kNauxPot = kNaux + 3 };

// Which slots of the packed per-particle state hold what; the integrated variables are the
// `nvar` reals of the swarm field "state" so that the TS Vec is a zero-copy view of it.
struct StateLayout {
  PetscInt nvar = 6;
  PetscInt ix = 0, iv = 3;  // position and velocity, 3 components each
  PetscInt iu = -1;         // specific internal energy (adiabatic EOS)
  PetscInt ialpha = -1;     // viscosity parameter when it is integrated (mm97)
  PetscInt iB = -1;         // magnetic field B (or B/rho with -mhd_induction b_over_rho), 3 components
  PetscInt ipsi = -1;       // cleaning field: psi (dedner) or psi/c_h (constrained)
  PetscInt iA = -1;         // periodic part A' of the vector potential, 3 components
  PetscInt iphi = -1;       // pseudo-Lorenz gauge scalar phi
  PetscInt iealpha = -1, iebeta = -1;  // periodic parts alpha', beta' of the Euler potentials
  PetscInt naux = kNauxCore;           // values per particle of the swarm field "aux" (enum Aux): kNaux with individual steps
  std::vector<std::pair<std::string, PetscInt>> names;  // slot names for output
  PetscInt Add(const std::string &name, PetscInt ncomp) {
    PetscInt off = nvar;
    nvar += ncomp;
    names.emplace_back(name, off);
    return off;
  }
};

// Rectangular domain; axes >= dim are inactive (coordinate 0). Non-periodic axes hold fixed
// boundary particles in a layer outside [lo, hi] (the setup puts them there).
struct Domain {
  PetscInt dim = 3;
  std::array<PetscReal, 3> lo{{0, 0, 0}}, hi{{1, 1, 1}};
  std::array<PetscBool, 3> periodic{{PETSC_TRUE, PETSC_TRUE, PETSC_TRUE}};
  PetscReal L(int d) const { return hi[d] - lo[d]; }
};

// Per-particle quantities that the density pass produces and the force pass reads on owned
// and ghost particles (one halo broadcast of kNq reals after the density pass).
// qVsig: fast magnetosonic speed sqrt(c^2 + B^2/(mu0 rho)) (= c without MHD); qAlphaB: artificial
// resistivity; qEta: physical resistivity eta_i; qVpP: the grad-h coefficient P_i of the variational
// vector-potential force (-mhd_vp_force variational, mhd/potentials.cpp).
enum Q : int { qM = 0, qH, qRho, qOmega, qP, qCs, qAlpha, qFlag, qDivv, qVsig, qAlphaB, qEta, qVpP, kNq };


}  // namespace spmhd
