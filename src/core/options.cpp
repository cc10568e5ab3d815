// Options of the core (-sph_*, -eos_*, -av_*, -ac_*, run control), validation of their values
// and set-up of the particles from a setup or a restart file.
#include <petsctime.h>
#include <petscviewer.h>

#include <cmath>
#include <cstring>

#include "core/options_check.hpp"
#include "core/sim.hpp"
#include "integrators/arkode.hpp"
#include "integrators/leapfrog.hpp"
#include "integrators/ts_options.hpp"
#include "setups/setups.hpp"
#include "kinematic/kinematic.hpp"
#include "mhd/mhd.hpp"
#include "mhd/potentials.hpp"
#include "sph/switches.hpp"

namespace spmhd {

namespace {
const char *const kEosNames[] = {"adiabatic", "isothermal"};
const char *const kAvNames[] = {"none", "mm97", "cd10"};
const char *const kIntegratorNames[] = {"ts", "arkode"};
const char *const kEtaSplitNames[] = {"be", "cn"};
const char *const kInductionNames[] = {"b", "b_over_rho"};
const char *const kCleaningNames[] = {"none", "dedner", "constrained"};
const char *const kArNames[] = {"none", "const", "tp13"};
const char *const kVpGaugeNames[] = {"none", "pseudo_lorenz"};
const char *const kVpForceNames[] = {"maxwell", "variational"};
const char *const kVpCurlNames[] = {"difference", "corrected"};

}  // namespace

PetscErrorCode Sim::SetFromOptions() {
  PetscFunctionBegin;
  PetscCall(TSLeapfrogRegister());
  PetscCall(SetupRegisterAll());
  PetscCall(RegisterLogEvents());
  PetscBool help = PETSC_FALSE;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));

  char buf[PETSC_MAX_PATH_LEN];
  PetscBool set;
  // Run control and setup choice.
  PetscOptionsBegin(comm_, Prefix(), "spmhd run control", "Run");
  PetscCall(PetscStrncpy(buf, m_.setup.c_str(), sizeof(buf)));
  PetscCall(PetscOptionsFList("-setup", "Initial conditions", "", SetupList(), buf, buf, sizeof(buf), &set));
  m_.setup = buf;
  PetscCheck(!external_ || m_.setup == "caller", comm_, PETSC_ERR_ARG_INCOMP,
             "-setup %s: the particles were handed over by SpmhdSetParticles (use -setup caller or leave -setup out)", m_.setup.c_str());
  PetscCall(PetscOptionsString("-restart", "Continue from this snapshot file", "", "", buf, sizeof(buf), &set));
  if (set) ctl_.restart_file = buf;
  PetscCall(PetscStrncpy(buf, ctl_.output_dir.c_str(), sizeof(buf)));
  PetscCall(PetscOptionsString("-output_dir", "Directory for snapshots and diagnostics.csv", "", buf, buf, sizeof(buf), &set));
  ctl_.output_dir = buf;
  PetscCall(PetscOptionsReal("-output_dt", "Time between snapshots (0: first and last only)", "", ctl_.output_dt, &ctl_.output_dt, nullptr));
  PetscCall(PetscOptionsInt("-diag_every", "Steps between rows of diagnostics.csv", "", ctl_.diag_every, &ctl_.diag_every, nullptr));
  PetscCall(PetscOptionsBool("-diag_fresh", "diagnostics.csv rows from a density pass at the state (default: E_mag, div B from the step's last pass where it saw the same positions)", "",
                             ctl_.diag_fresh, &ctl_.diag_fresh, nullptr));
  PetscCall(PetscOptionsReal("-migrate_margin", "0: migrate and rebuild the halo every step (restarts from any step repeat the run bit for bit); > 0: only when a particle is this fraction of a DMDA cell outside its rank's block", "",
                             ctl_.migrate_margin, &ctl_.migrate_margin, nullptr));
  PetscCall(PetscOptionsInt("-progress_every", "Steps between progress lines", "", ctl_.progress_every, &ctl_.progress_every, nullptr));
  PetscCall(PetscOptionsInt("-max_steps", "Stop after this many steps", "", ctl_.max_steps, &ctl_.max_steps, nullptr));
  PetscCall(PetscOptionsReal("-max_memory", "Memory limit of the run in GiB, all ranks together (0: the memory available on the nodes)", "",
                             ctl_.max_memory, &ctl_.max_memory, nullptr));
  PetscCall(PetscOptionsReal("-max_walltime", "End the run with a restart snapshot after the step that passes this many seconds of wall time (0: no limit)", "",
                             ctl_.max_walltime, &ctl_.max_walltime, nullptr));
  PetscCheck(ctl_.max_walltime >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-max_walltime %g: must be >= 0 seconds", (double)ctl_.max_walltime);
  PetscCall(PetscTime(&ctl_.wall_start));
  PetscCall(PetscOptionsBool("-quiet", "Silence the progress line", "", ctl_.quiet, &ctl_.quiet, nullptr));
  PetscCall(PetscOptionsReal("-fit_growth_from", "At the end, print the least-squares growth rate of ln E_mag over t >= T (< 0: off)", "",
                             ctl_.fit_growth_from, &ctl_.fit_growth_from, nullptr));
  PetscInt integ = 0;
  PetscCall(PetscOptionsEList("-integrator", "Integrator family", "", kIntegratorNames, 2, kIntegratorNames[0], &integ, nullptr));
  ctl_.integrator = kIntegratorNames[integ];
  PetscOptionsEnd();

  SetupFn setup_fn;
  PetscCall(SetupFind(m_.setup.c_str(), &setup_fn));
  PetscCheck(setup_fn, comm_, PETSC_ERR_ARG_UNKNOWN_TYPE, "-setup: unknown setup '%s'", m_.setup.c_str());
  // Setup defaults (dim, gamma, t_final); with -help every setup lists its options.
  InitialConditions defaults;
  SetupContext sc;
  sc.comm = comm_;
  sc.prefix = Prefix();
  sc.par = &par_;
  sc.ic = &defaults;
  sc.external = external_.get();
  PetscCall(PetscOptionsHasName(nullptr, Prefix(), "-dim", &sc.dim_set));
  if (help) {
    for (SetupFn fn : SetupAll()) {
      InitialConditions scratch;
      Params pscratch = par_;
      SetupContext hc = sc;
      hc.par = &pscratch;
      hc.ic = &scratch;
      PetscCall(fn(&hc));
    }
  }
  PetscCall(setup_fn(&sc));
  ctl_.t_final = defaults.t_final;
  par_.gamma = defaults.gamma;
  par_.mhd.on = defaults.mhd;
  par_.kin.flow = defaults.kinematic;

  PetscOptionsBegin(comm_, Prefix(), "spmhd SPH core", "SPH");
  PetscCall(PetscOptionsInt("-dim", "Spatial dimension", "", par_.dim, &par_.dim, nullptr));
  PetscCall(PetscOptionsReal("-t_final", "End time", "", ctl_.t_final, &ctl_.t_final, nullptr));
  PetscInt kt = (PetscInt)par_.kernel;
  PetscCall(PetscOptionsEList("-sph_kernel", "Smoothing kernel", "", kernels::kTypeNames, kernels::kNumTypes,
                              kernels::kTypeNames[kt], &kt, &set));
  par_.kernel = (kernels::Type)kt;
  par_.hfact = kernels::DefaultHfact(par_.kernel);
  PetscCall(PetscOptionsReal("-sph_hfact", "h = hfact (m/rho)^(1/dim) (default per kernel)", "", par_.hfact, &par_.hfact, nullptr));
  PetscCall(PetscOptionsReal("-sph_htol", "Relative tolerance of the h-rho iteration", "", par_.htol, &par_.htol, nullptr));
  PetscCall(PetscOptionsReal("-sph_cfl", "Courant factor", "", par_.cfl, &par_.cfl, nullptr));
  PetscCall(PetscOptionsReal("-sph_cforce", "Force time-step factor", "", par_.cforce, &par_.cforce, nullptr));
  {
    // The skin serves the h iteration and, with several evaluations per list (RK stages, lists kept
    // across steps by -migrate_margin), the drift between them. With one evaluation per step and a
    // list built each step, a thin one saves the pairs beyond the support (Sedov 3D nx 32: -25% wall
    // time, no more builds); with RK4 it would rebuild the list at most stages.
    char ts_type[64] = "";
    PetscBool ts_set;
    PetscCall(PetscOptionsGetString(nullptr, Prefix(), "-ts_type", ts_type, sizeof(ts_type), &ts_set));
    const bool single = ctl_.integrator == "ts" && ts_set && (!std::strcmp(ts_type, "leapfrog") || !std::strcmp(ts_type, "euler")) &&
                        ctl_.migrate_margin == 0;
    par_.skin = single ? 0.03 : 0.1;
  }
  PetscCall(PetscOptionsReal("-sph_skin", "Neighbour-list skin (fraction of the support; default 0.03 with one evaluation per step: -ts_type leapfrog or euler and -migrate_margin 0; else 0.1)", "",
                             par_.skin, &par_.skin, nullptr));
  PetscInt eos = (PetscInt)par_.eos;
  PetscCall(PetscOptionsEList("-eos_type", "Equation of state", "", kEosNames, 2, kEosNames[eos], &eos, nullptr));
  par_.eos = (Eos)eos;
  PetscCall(PetscOptionsReal("-eos_gamma", "Adiabatic index (default per setup)", "", par_.gamma, &par_.gamma, nullptr));
  PetscCall(PetscOptionsReal("-eos_cs", "Isothermal sound speed", "", par_.cs_iso, &par_.cs_iso, nullptr));
  PetscInt av = (PetscInt)par_.av_switch;
  PetscCall(PetscOptionsEList("-av_switch", "Artificial viscosity switch", "", kAvNames, 3, kAvNames[av], &av, nullptr));
  par_.av_switch = (AvSwitch)av;
  PetscCall(PetscOptionsReal("-av_alpha", "Viscosity alpha (alpha_max with a switch)", "", par_.av_alpha, &par_.av_alpha, nullptr));
  PetscCall(PetscOptionsReal("-av_alpha_min", "Floor of alpha with a switch", "", par_.av_alpha_min, &par_.av_alpha_min, nullptr));
  PetscCall(PetscOptionsReal("-av_beta", "Quadratic viscosity beta (v_sig = c + beta |w|)", "", par_.av_beta, &par_.av_beta, nullptr));
  PetscCall(PetscOptionsReal("-av_tau", "Switch decay constant: tau = h/(av_tau c)", "", par_.av_tau, &par_.av_tau, nullptr));
  PetscCall(PetscOptionsReal("-ac_alpha", "Artificial conductivity alpha_u (Price 2008)", "", par_.ac_alpha, &par_.ac_alpha, nullptr));
  PetscOptionsEnd();

  MhdParams &mp = par_.mhd;
  PetscInt fm;
  PetscBool gauge_set, vp_smooth_set, vp_force_set, vp_curl_set, ep_diss_set;
  PetscOptionsBegin(comm_, Prefix(), "spmhd ideal MHD", "MHD");
  PetscCall(PetscOptionsBool("-mhd", "Evolve a magnetic field (default: on for MHD setups)", "", mp.on, &mp.on, nullptr));
  PetscCall(PetscOptionsReal("-mhd_mu0", "Vacuum permeability in code units", "", mp.mu0, &mp.mu0, nullptr));
  PetscInt ind = (PetscInt)mp.induction;
  PetscCall(PetscOptionsEList("-mhd_induction", "Integrated field: B or B/rho", "", kInductionNames, 2, kInductionNames[ind], &ind, nullptr));
  mp.induction = (Induction)ind;
  PetscCall(PetscOptionsBool("-mhd_divb_subtract", "Subtract B div B from the force (Borve et al. 2001)", "", mp.divb_subtract, &mp.divb_subtract, nullptr));
  PetscCall(PetscOptionsReal("-mhd_divb_subtract_beta", "Subtraction off above this plasma beta, full below beta/5 (0: everywhere)", "",
                             mp.subtract_beta, &mp.subtract_beta, nullptr));
  PetscInt cl = (PetscInt)mp.cleaning;
  PetscCall(PetscOptionsEList("-mhd_cleaning", "div B cleaning", "", kCleaningNames, 3, kCleaningNames[cl], &cl, nullptr));
  mp.cleaning = (Cleaning)cl;
  PetscCall(PetscOptionsReal("-mhd_clean_ch_factor", "Cleaning speed c_h / max fast speed", "", mp.ch_factor, &mp.ch_factor, nullptr));
  PetscCall(PetscOptionsReal("-mhd_clean_sigma", "psi decay: tau = h/(sigma c_h) (default 0.3 in 1D/2D, 1 in 3D)", "", mp.sigma, &mp.sigma, nullptr));
  PetscCall(PetscOptionsBool("-mhd_clean_heat", "Deposit the energy removed by the psi damping as heat (exact energy conservation)", "",
                             mp.clean_heat, &mp.clean_heat, nullptr));
  PetscCall(PetscOptionsInt("-mhd_smooth_every", "Kernel-smooth B every N steps (0: never)", "", mp.smooth_every, &mp.smooth_every, nullptr));
  PetscInt ar = (PetscInt)mp.ar;
  PetscCall(PetscOptionsEList("-mhd_ar", "Artificial resistivity", "", kArNames, 3, kArNames[ar], &ar, nullptr));
  mp.ar = (ArSwitch)ar;
  PetscCall(PetscOptionsReal("-mhd_ar_alpha", "alpha_B (const) or its maximum (tp13)", "", mp.ar_alpha, &mp.ar_alpha, nullptr));
  fm = (PetscInt)mp.formulation;
  PetscCall(PetscOptionsEList("-mhd_formulation", "What carries the field: B, the vector potential A (B = curl A) or Euler potentials (B = grad alpha x grad beta)",
                              "", kFormulationNames, 3, kFormulationNames[fm], &fm, nullptr));
  mp.formulation = (Formulation)fm;
  PetscInt gauge = (PetscInt)mp.vp_gauge;
  PetscCall(PetscOptionsEList("-mhd_vp_gauge", "Gauge of the vector potential: advective (none) or pseudo-Lorenz (Stasyszyn & Elstner 2015)", "",
                              kVpGaugeNames, 2, kVpGaugeNames[gauge], &gauge, &gauge_set));
  mp.vp_gauge = (VpGauge)gauge;
  PetscCall(PetscOptionsBool("-mhd_vp_smooth", "Kernel-average B = curl A before the force uses it", "", mp.vp_smooth, &mp.vp_smooth, &vp_smooth_set));
  PetscInt vpf = (PetscInt)mp.vp_force;
  PetscCall(PetscOptionsEList("-mhd_vp_force", "Force with the vector potential: Maxwell stress of B = curl A, or variational (-grad of E_mag: energy-conserving)",
                              "", kVpForceNames, 2, kVpForceNames[vpf], &vpf, &vp_force_set));
  mp.vp_force = (VpForce)vpf;
  PetscInt vpc = (PetscInt)mp.vp_curl;
  PetscCall(PetscOptionsEList("-mhd_vp_curl", "Gradient in B = curl A: SPH difference form, or corrected (exact for linear A on any particle arrangement)",
                              "", kVpCurlNames, 2, kVpCurlNames[vpc], &vpc, &vp_curl_set));
  mp.vp_curl = (VpCurl)vpc;
  PetscCall(PetscOptionsReal("-mhd_ep_diss", "Artificial dissipation alpha_B of the Euler potentials (0: ideal)", "", mp.ep_diss, &mp.ep_diss, &ep_diss_set));
  PetscOptionsEnd();
  KinematicParams &kp = par_.kin;
  PetscOptionsBegin(comm_, Prefix(), "spmhd kinematic mode", "Kinematic");
  PetscInt kf = (PetscInt)kp.flow;
  PetscCall(PetscOptionsEList("-kinematic_flow", "Prescribed velocity field (forces not applied)", "", kKinematicFlowNames, 2,
                              kKinematicFlowNames[kf], &kf, nullptr));
  kp.flow = (KinematicFlow)kf;
  PetscInt kpart = kp.fixed ? 0 : 1;
  PetscCall(PetscOptionsEList("-kinematic_particles",
                              "fixed: particles stay on their lattice, field equations in Eulerian form; moving: dx/dt = v(x) (Lagrangian)", "",
                              kKinematicParticleNames, 2, kKinematicParticleNames[kpart], &kpart, nullptr));
  kp.fixed = kpart == 0 ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsReal("-roberts_u0", "Roberts flow amplitude U0", "", kp.u0, &kp.u0, nullptr));
  PetscCall(PetscOptionsReal("-roberts_k", "Roberts flow wavenumber k (cells of side pi/k)", "", kp.k, &kp.k, nullptr));
  PetscOptionsEnd();
  PetscCheck(kp.flow == KinematicFlow::None || !kp.fixed || mp.formulation != Formulation::B || !mp.on || mp.induction == Induction::B, comm_,
             PETSC_ERR_ARG_INCOMP,
             "-kinematic_particles fixed with -mhd_formulation b needs -mhd_induction b (the Eulerian induction has no B/rho form)");
  PetscCheck(kp.k > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-roberts_k must be positive (got %g)", (double)kp.k);
  const bool potentials = mp.formulation != Formulation::B;
  PetscCheck(!(gauge_set || vp_smooth_set || vp_force_set || vp_curl_set) || mp.formulation == Formulation::VectorPotential, comm_,
             PETSC_ERR_ARG_INCOMP, "-mhd_vp_gauge, -mhd_vp_smooth, -mhd_vp_force and -mhd_vp_curl need -mhd_formulation vector_potential");
  PetscCheck(mp.vp_force != VpForce::Variational ||
                 (mp.vp_gauge == VpGauge::PseudoLorenz && !mp.vp_smooth && !mp.divb_subtract &&
                  kp.flow == KinematicFlow::None),
             comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_vp_force variational is the gradient of E_mag of curl A under the pseudo-Lorenz advection of A: not with "
             "-mhd_vp_gauge none, -mhd_vp_smooth, -mhd_divb_subtract or -kinematic_flow (no forces)");
  PetscCheck(!ep_diss_set || mp.formulation == Formulation::EulerPotentials, comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_ep_diss needs -mhd_formulation euler_potentials");
  PetscCheck(mp.ep_diss >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_ep_diss must be >= 0 (got %g)", (double)mp.ep_diss);
  PetscCheck(!potentials || (mp.cleaning == Cleaning::None && mp.induction == Induction::B && mp.smooth_every == 0), comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_formulation %s: -mhd_cleaning, -mhd_induction and -mhd_smooth_every act on the B slot of -mhd_formulation b (B is not integrated here)",
             kFormulationNames[fm]);
  PetscCheck(mp.formulation != Formulation::EulerPotentials || mp.ar == ArSwitch::None, comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_ar with -mhd_formulation euler_potentials: use -mhd_ep_diss (the Euler potentials' own dissipation)");
  ResistParams &rp = mp.resist;
  PetscOptionsBegin(comm_, Prefix(), "spmhd physical resistivity", "Resistivity");
  PetscCall(PetscOptionsReal("-mhd_eta", "Ohmic resistivity eta (dB/dt = eta Laplacian B)", "", rp.eta, &rp.eta, nullptr));
  PetscCall(PetscOptionsReal("-mhd_eta_cfl", "Explicit diffusive limit dt < C h^2/eta", "", rp.cfl, &rp.cfl, nullptr));
  PetscCall(PetscOptionsBool("-mhd_eta_implicit",
                             "Implicit Ohmic term: IMEX with -ts_type arkimex or -integrator arkode -arkode_mode imex, else a substep (-mhd_eta_split)",
                             "", rp.implicit, &rp.implicit, nullptr));
  PetscInt sp = (PetscInt)rp.split;
  PetscCall(PetscOptionsEList("-mhd_eta_split", "Implicit substep after an explicit step: backward Euler or Crank-Nicolson", "", kEtaSplitNames, 2,
                              kEtaSplitNames[sp], &sp, nullptr));
  rp.split = (EtaSplit)sp;
  PetscOptionsEnd();
  PetscCheck(rp.eta >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_eta must be >= 0 (got %g)", (double)rp.eta);
  PetscCheck(rp.cfl > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_eta_cfl must be positive (got %g)", (double)rp.cfl);
  PetscCheck(rp.eta == 0 || mp.on, comm_, PETSC_ERR_ARG_INCOMP, "-mhd_eta needs a magnetic field (an MHD setup or -mhd)");
  PetscCheck(rp.eta == 0 || mp.formulation != Formulation::EulerPotentials, comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_eta acts on B or on A: not available with -mhd_formulation euler_potentials (advected alpha, beta cannot diffuse the field)");
  PetscCheck(!rp.implicit || mp.formulation != Formulation::EulerPotentials, comm_, PETSC_ERR_ARG_INCOMP,
             "-mhd_eta_implicit: the Euler potentials have no Ohmic term (use -mhd_formulation b or vector_potential)");
  PetscCheck(mp.mu0 > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_mu0 must be positive (got %g)", (double)mp.mu0);
  PetscCheck(mp.subtract_beta >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_divb_subtract_beta must be >= 0 (got %g)", (double)mp.subtract_beta);
  PetscCheck(mp.ch_factor > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_clean_ch_factor must be positive (got %g)", (double)mp.ch_factor);
  PetscCheck(mp.smooth_every >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_smooth_every must be >= 0");
  PetscCheck(mp.ar_alpha >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-mhd_ar_alpha must be >= 0 (got %g)", (double)mp.ar_alpha);

  // An option of a scheme this run does not have is read (so -help lists it), but must not pass
  // silently: the MHD options without a magnetic field, -eos_cs and -eos_gamma with the other EOS.
  {
    const char *o;
    PetscCall(FirstOptionSet(Prefix(),
                             {"-mhd_mu0", "-mhd_induction", "-mhd_divb_subtract", "-mhd_divb_subtract_beta", "-mhd_cleaning", "-mhd_clean_ch_factor",
                              "-mhd_clean_sigma", "-mhd_clean_heat", "-mhd_smooth_every", "-mhd_ar", "-mhd_ar_alpha", "-mhd_formulation", "-mhd_vp_gauge",
                              "-mhd_vp_smooth", "-mhd_vp_force", "-mhd_vp_curl", "-mhd_ep_diss", "-mhd_eta_cfl", "-mhd_eta_implicit", "-mhd_eta_split"},
                             &o));
    PetscCheck(!o || mp.on, comm_, PETSC_ERR_ARG_INCOMP, "%s has no effect: this run has no magnetic field (-setup %s is hydrodynamic; -mhd turns a field on)", o,
               m_.setup.c_str());
    PetscCall(FirstOptionSet(Prefix(), {par_.eos == Eos::Adiabatic ? "-eos_cs" : "-eos_gamma"}, &o));
    PetscCheck(!o, comm_, PETSC_ERR_ARG_INCOMP, "%s has no effect with -eos_type %s (%s)", o, kEosNames[(int)par_.eos],
               par_.eos == Eos::Adiabatic ? "P = (gamma - 1) rho u: -eos_cs is the isothermal sound speed" : "P = c_s^2 rho: set -eos_cs");
  }
  PetscCheck(par_.dim >= 1 && par_.dim <= 3, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-dim must be 1, 2 or 3 (got %" PetscInt_FMT ")", par_.dim);
  PetscCheck(par_.hfact > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-sph_hfact must be positive (got %g)", (double)par_.hfact);
  PetscCheck(par_.htol > 0 && par_.htol < 0.1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-sph_htol must be in (0, 0.1) (got %g)", (double)par_.htol);
  PetscCheck(par_.cfl > 0 && par_.cfl <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-sph_cfl must be in (0, 1] (got %g)", (double)par_.cfl);
  PetscCheck(par_.cforce > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-sph_cforce must be positive (got %g)", (double)par_.cforce);
  PetscCheck(par_.skin >= 0 && par_.skin <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-sph_skin must be in [0, 1] (got %g)", (double)par_.skin);
  PetscCheck(par_.gamma > 1 || par_.eos == Eos::Isothermal, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-eos_gamma must exceed 1 (got %g)", (double)par_.gamma);
  PetscCheck(par_.cs_iso > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-eos_cs must be positive (got %g)", (double)par_.cs_iso);
  PetscCheck(par_.av_alpha >= 0 && par_.av_alpha_min >= 0 && par_.av_alpha_min <= par_.av_alpha, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-av_alpha and -av_alpha_min must satisfy 0 <= av_alpha_min <= av_alpha (got %g, %g)", (double)par_.av_alpha, (double)par_.av_alpha_min);
  PetscCheck(par_.av_tau > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-av_tau must be positive (got %g)", (double)par_.av_tau);
  PetscCheck(par_.ac_alpha >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-ac_alpha must be non-negative (got %g)", (double)par_.ac_alpha);
  PetscCheck(ctl_.t_final >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-t_final must be non-negative (got %g)", (double)ctl_.t_final);
  PetscCheck(ctl_.output_dt >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-output_dt must be non-negative (got %g)", (double)ctl_.output_dt);
  PetscCheck(ctl_.migrate_margin >= 0 && ctl_.migrate_margin <= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-migrate_margin must be in [0, 1] (got %g)",
             (double)ctl_.migrate_margin);
  PetscCheck(ctl_.diag_every >= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-diag_every must be >= 1");
  PetscCheck(ctl_.progress_every >= 1, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-progress_every must be >= 1");
  PetscCheck(ctl_.max_memory >= 0, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-max_memory must be >= 0 GiB (got %g)", (double)ctl_.max_memory);
  PetscCheck(ctl_.fit_growth_from < 0 || mp.on, comm_, PETSC_ERR_ARG_INCOMP, "-fit_growth_from needs a magnetic field (-mhd)");

  // Packed-state layout for the active schemes.
  lay_ = StateLayout();
  lay_.names = {{"x", 0}, {"v", 3}};
  if (par_.eos == Eos::Adiabatic) lay_.iu = lay_.Add("u", 1);
  ViscosityRegisterSlots(par_, &lay_);
  MhdRegisterSlots(par_, &lay_);

  PetscCall(st_.SetFromOptions(help));
  // the bins' slots only where there are bins, and the last B where it is not a state slot
  lay_.naux = !st_.Blocks() ? kNauxCore : par_.mhd.on && par_.mhd.formulation != Formulation::B ? kNauxPot : kNaux;
  // Keep the full option string for the snapshots.
  char *opts;
  PetscCall(PetscOptionsGetAll(nullptr, &opts));
  m_.options_string = opts;
  PetscCall(PetscFree(opts));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::InsertInitialConditions(const InitialConditions &ic) {
  PetscFunctionBegin;
  const PetscInt n = ic.Count();
  std::vector<PetscReal> state(n * lay_.nvar, 0.0), aux(n * lay_.naux, 0.0);
  std::vector<PetscInt64> gid(n);
  const PetscReal alpha0 = ViscosityInitialAlpha(par_);
  for (PetscInt p = 0; p < n; ++p) {
    PetscReal *s = &state[p * lay_.nvar];
    for (int d = 0; d < 3; ++d) {
      s[lay_.ix + d] = ic.x[3 * p + d];
      s[lay_.iv + d] = ic.v[3 * p + d];
    }
    if (lay_.iu >= 0) s[lay_.iu] = ic.u[p];
    if (lay_.ialpha >= 0) s[lay_.ialpha] = alpha0;
    if (par_.kin.flow != KinematicFlow::None) KinematicVelocity(par_.kin, s + lay_.ix, s + lay_.iv);
    if (lay_.iA >= 0)
      for (int d = 0; d < 3; ++d) s[lay_.iA + d] = ic.A[3 * p + d];
    if (lay_.iealpha >= 0) {
      s[lay_.iealpha] = ic.ealpha[p];
      s[lay_.iebeta] = ic.ebeta[p];
    }
    if (lay_.iB >= 0 && !ic.B.empty()) {
      // b_over_rho: B/rho with the density that the setup's h implies, rho = m (hfact/h)^dim
      const PetscReal rho = ic.m[p] * IntPow(par_.hfact / ic.h[p], (int)par_.dim);
      const PetscReal f = par_.mhd.induction == Induction::BOverRho ? 1.0 / rho : 1.0;
      for (int d = 0; d < 3; ++d) s[lay_.iB + d] = f * ic.B[3 * p + d];
    }
    aux[p * lay_.naux + aH] = ic.h[p];
    aux[p * lay_.naux + aAlphaCD] = alpha0;
    aux[p * lay_.naux + aAlphaLoc] = alpha0;
    gid[p] = ic.gid.empty() ? ic.id_offset + p : ic.gid[p];
  }
  PetscCall(store_.Add(n, state.data(), gid.data(), ic.m.data(), ic.flag.data(), aux.data()));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::SetUp() {
  PetscFunctionBegin;
  if (!ctl_.restart_file.empty()) {
    PetscCall(out_.ReadRestart(ctl_.restart_file));
    restarted_ = PETSC_TRUE;
    PetscFunctionReturn(0);
  }
  SetupFn fn;
  PetscCall(SetupFind(m_.setup.c_str(), &fn));
  InitialConditions ic;
  SetupContext sc;
  sc.phase = SetupContext::Phase::Build;
  sc.comm = comm_;
  sc.prefix = Prefix();
  sc.par = &par_;
  sc.ic = &ic;
  sc.external = external_.get();
  sc.nvar = lay_.nvar;
  sc.max_memory = ctl_.max_memory * 1073741824.0;
  PetscCall(fn(&sc));
  if (par_.mhd.on && par_.mhd.formulation == Formulation::VectorPotential)
    PetscCheck(ic.has_A, comm_, PETSC_ERR_ARG_INCOMP, "-mhd_formulation vector_potential: setup %s provides no vector potential A",
               m_.setup.c_str());
  if (par_.mhd.on && par_.mhd.formulation == Formulation::EulerPotentials)
    PetscCheck(ic.has_euler, comm_, PETSC_ERR_ARG_INCOMP,
               "-mhd_formulation euler_potentials: the field of setup %s has no Euler-potential representation (B = grad alpha x grad beta with "
               "advected alpha, beta cannot hold it)",
               m_.setup.c_str());
  par_.mhd.bg = ic.bg;
  out_.SetExactField(ic.exact_B);
  // Every particle needs a positive mass and a starting h.
  for (PetscInt p = 0; p < ic.Count(); ++p) {
    PetscCheck(ic.m[p] > 0 && ic.h[p] > 0, comm_, PETSC_ERR_PLIB, "setup %s made a particle with m = %g, h = %g", m_.setup.c_str(),
               (double)ic.m[p], (double)ic.h[p]);
  }
  dom_ = ic.dom;
  dom_.dim = par_.dim;
  PetscReal hmax = 0;
  for (PetscReal h : ic.h) hmax = std::max(hmax, h);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &hmax, 1, MPIU_REAL, MPI_MAX, comm_));
  m_.grid_lo = ic.grid_lo;
  m_.grid_hi = ic.grid_hi;
  m_.cell_min = kernels::Radius(par_.kernel) * (1 + par_.skin) * hmax;  // DMDA cell >= neighbour-search reach
  PetscCall(store_.Create(comm_, dom_, m_.grid_lo, m_.grid_hi, m_.cell_min, lay_.nvar, lay_.naux, Prefix()));
  PetscCall(InsertInitialConditions(ic));
  PetscCall(st_.Migrate());
  PetscFunctionReturn(0);
}

}  // namespace spmhd
