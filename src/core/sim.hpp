// One spmhd module instance: the particles, their halo and neighbour list, the SPH right-hand
// side, the time integrator loop and output. The public C API in include/spmhd/spmhd.hpp wraps it.
#pragma once
#include <petscts.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/context.hpp"
#include "neighbours/neighbour_list.hpp"
#include "parallel/halo.hpp"
#include "particles/store.hpp"
#include "resistivity/ohmic.hpp"
#include "resistivity/resist_solver.hpp"
#include "sph/local.hpp"

namespace spmhd {

// Initial conditions produced by a setup: particles on this rank (any split; migration sorts it).
struct InitialConditions {
  Domain dom;
  std::array<PetscReal, 3> grid_lo{}, grid_hi{};  // DMDA box (domain + boundary layers)
  PetscReal gamma = 5.0 / 3.0;
  PetscReal t_final = 0.2;
  PetscBool mhd = PETSC_FALSE;           // the setup defines a magnetic field (Defaults phase)
  std::vector<PetscReal> x, v, u, m, h;  // x, v: 3 per particle
  std::vector<PetscReal> B;              // 3 per particle (MHD setups; empty otherwise)
  // The same field as potentials where the setup has them (see PotentialBackground): A' (3 per
  // particle) with has_A, alpha' and beta' with has_euler; bg holds the uniform parts.
  std::vector<PetscReal> A, ealpha, ebeta;
  PetscBool has_A = PETSC_FALSE, has_euler = PETSC_FALSE;
  PotentialBackground bg;
  KinematicFlow kinematic = KinematicFlow::None;  // the setup's default -kinematic_flow
  std::vector<PetscInt> flag;            // 1: fixed boundary particle
  PetscInt64 id_offset = 0;              // global id of this rank's first particle
  // Exact magnetic field B(x, t) where the setup has one (for the error line at the end of a run).
  std::function<void(const PetscReal x[3], PetscReal t, PetscReal B[3])> exact_B;
  PetscInt Count() const { return (PetscInt)m.size(); }
  void Push(const PetscReal xp[3], const PetscReal vp[3], PetscReal up, PetscReal mp, PetscReal hp, PetscInt fl) {
    x.insert(x.end(), xp, xp + 3);
    v.insert(v.end(), vp, vp + 3);
    u.push_back(up);
    m.push_back(mp);
    h.push_back(hp);
    flag.push_back(fl);
  }
  // MHD setups: the same plus the magnetic field B (code units with mu_0 = -mhd_mu0).
  void Push(const PetscReal xp[3], const PetscReal vp[3], PetscReal up, PetscReal mp, PetscReal hp, PetscInt fl,
            const PetscReal Bp[3]) {
    Push(xp, vp, up, mp, hp, fl);
    B.insert(B.end(), Bp, Bp + 3);
  }
};

// Output and run control (-t_final, -output_dir, -output_dt, -diag_every, -progress_every, ...).
struct RunControl {
  PetscReal t_final = 0.2;
  PetscReal output_dt = 0;
  PetscInt max_steps = 100000000;
  PetscReal max_memory = 0;  // -max_memory GiB (0: the memory available)
  PetscInt diag_every = 1;
  PetscInt progress_every = 20;
  PetscBool quiet = PETSC_FALSE;
  std::string output_dir = "out";
  std::string restart_file;
  std::string integrator = "ts";
  PetscReal fit_growth_from = -1;  // -fit_growth_from T: fit ln E_mag vs t for t >= T at the end (< 0: off)
};

struct Diagnostics {
  PetscReal ekin = 0, eint = 0, emag = 0, etot = 0, p[3] = {0, 0, 0}, divB_mean = 0, divB_max = 0;
  PetscReal eclean = 0;  // cleaning energy sum m psi^2/(2 mu0 c_h^2 rho) (Tricco, Price & Bate 2016)
};

class ArkodeIntegrator;

// How the Ohmic term enters the time integration (chosen from -mhd_eta_implicit and the integrator).
struct ResistScheme {
  PetscBool on = PETSC_FALSE;          // eta > 0 or an eta(x) callback
  PetscBool rhs_diffuse = PETSC_FALSE; // eta Laplacian(B) in the (explicit) RHS
  PetscBool rhs_heat = PETSC_FALSE;    // Ohmic heating in the (explicit) RHS
  PetscBool dt_limit = PETSC_FALSE;    // dt < -mhd_eta_cfl h^2/eta
  PetscBool split = PETSC_FALSE;       // implicit substep (-mhd_eta_split) after each explicit step
  PetscBool imex = PETSC_FALSE;        // implicit part of TS ARKIMEX or ARKODE (IFunction / fi)
};

class Sim {
 public:
  explicit Sim(MPI_Comm comm);
  Sim(const Sim &) = delete;
  Sim &operator=(const Sim &) = delete;
  ~Sim();

  void SetOptionsPrefix(const char *prefix) { prefix_ = prefix ? prefix : ""; }
  const char *Prefix() const { return prefix_.empty() ? nullptr : prefix_.c_str(); }
  PetscErrorCode SetFromOptions();           // reads every option (with the options prefix); validates
  PetscErrorCode SetUp();                    // builds the initial conditions (or reads -restart)
  PetscErrorCode Run();                      // integrates to t_final with output
  PetscErrorCode SetUpTS(TS ts);             // integrate with ts (a reference is kept) instead of the own TS
  PetscErrorCode Start();                    // F(y_0): halo, first dt and the leapfrog's starting rate (once)
  PetscErrorCode Advance(PetscReal dt);      // one step, switch update, migration and halo rebuild
  PetscErrorCode ComputeRHS(PetscReal t, Vec U, Vec F);      // the SPH RHS of the packed state U at time t
  PetscErrorCode ComputeRHSFresh(PetscReal t, Vec U, Vec F); // the same with the halo first rebuilt from U
  PetscErrorCode Density(Vec U);             // density pass only (for output), h guesses kept
  PetscErrorCode ComputeDiagnostics(Vec U, Diagnostics *d);  // with MHD: runs a density pass
  PetscErrorCode SmoothMagneticField();  // -mhd_smooth_every: B <- kernel average of B
  PetscErrorCode MagneticDiagnostics(Vec U, Diagnostics *d);
  // Ohmic resistivity: G = eta Laplacian(B) alone (the implicit part; zero outside the B slot), and
  // A = a I - b L assembled at the state U (both run a density pass at U).
  PetscErrorCode ComputeResistiveRHS(Vec U, Vec G);
  PetscErrorCode AssembleResistive(Vec U, PetscReal a, PetscReal b, Mat A);
  PetscErrorCode ResistSubstep(PetscReal dt);  // -mhd_eta_split substep on the swarm state
  ResistSolver &Resist() { return resist_; }
  const ResistScheme &Resistivity() const { return rs_; }
  PetscErrorCode SetEtaFunction(EtaFunction f, void *ctx);  // eta(x) from a coupling code (after SetFromOptions)
  PetscErrorCode CreateStateVec(Vec *U);     // zero-copy view of the swarm field "state"
  PetscErrorCode DestroyStateVec(Vec *U);

  // Access for the coupling API, tests and output.
  MPI_Comm Comm() const { return comm_; }
  const Params &Par() const { return par_; }
  const StateLayout &Layout() const { return lay_; }
  const Domain &Dom() const { return dom_; }
  ParticleStore &Store() { return store_; }
  const LocalParticles &Local() const { return lp_; }
  const RunControl &Control() const { return ctl_; }
  TS Ts() const { return ts_; }
  PetscReal Time() const { return time_; }
  PetscReal TimeStep() const { return dt_next_; }  // Courant and force limit from the last step's RHS evaluations
  PetscInt Step() const { return step_; }
  PetscInt64 RhsEvaluations() const { return nrhs_; }
  PetscErrorCode WriteSnapshot(const std::string &path);
  PetscErrorCode BuildHalo();
  PetscErrorCode BuildHaloFrom(const PetscReal *state, const PetscReal *aux);
  // Hook for coupling codes: called after the SPH rates are computed at time t, may add to them.
  using ExternalForce = PetscErrorCode (*)(void *ctx, PetscReal t, PetscInt n, const StateLayout &lay, const PetscReal *state,
                                           const PetscReal *mass, PetscReal *rates);
  void SetExternalForce(ExternalForce f, void *ctx) { ext_force_ = f; ext_ctx_ = ctx; }

  struct Events {
    PetscLogEvent rhs, halo, neighbours, density, force, migrate, output, resist_assemble, resist_solve;
    PetscLogStage stage_step, stage_io, stage_resist, stage_neighbours, stage_density, stage_force;
  };
  static Events ev;

 private:
  PetscErrorCode PrepareLocal(const PetscReal *u, PetscBool for_output, PetscReal *rates);
  PetscErrorCode HaloValid(PetscReal hmax_local, PetscBool *valid);
  PetscErrorCode BuildNeighbours(PetscBool for_output);
  PetscErrorCode PrepareAt(Vec U);
  PetscErrorCode PostStep(PetscReal dt);
  PetscErrorCode Migrate();
  PetscErrorCode ChooseResistScheme();
  PetscErrorCode AttachTS();  // the RHS function on ts_, no step or time limit (the loop stops)
  PetscErrorCode StepTS(PetscReal dt);
  PetscErrorCode StepArkode(PetscReal dt, PetscReal t_stop);
  PetscErrorCode ExactError();
  PetscErrorCode WriteOutput(PetscInt index);
  PetscErrorCode ReadRestart();
  PetscErrorCode InsertInitialConditions(const InitialConditions &ic);
  PetscErrorCode Progress(double wall_start, PetscReal dt, PetscBool force);
  PetscErrorCode AppendDiagnostics(PetscReal dt);
  PetscErrorCode MagneticFieldLocal();
  PetscErrorCode ReportGrowthRate();

  MPI_Comm comm_;
  std::string prefix_;  // options prefix of every option the module reads
  Params par_;
  StateLayout lay_;
  Domain dom_;
  std::array<PetscReal, 3> grid_lo_{}, grid_hi_{};
  PetscReal cell_min_ = 0;
  RunControl ctl_;
  std::string setup_ = "kelvin_helmholtz";
  std::string options_string_;
  ParticleStore store_;
  Halo halo_;
  NeighbourList nl_;
  PetscBool nl_rhs_ = PETSC_FALSE;       // nl_ was built by an RHS evaluation since the halo was built
  PetscInt64 prep_id_ = -1;               // Vec (id, state) that lp_ was last prepared at by PrepareAt
  PetscObjectState prep_state_ = -1;
  LocalParticles lp_;
  std::vector<PetscReal> x_halo_;        // owned positions when the halo was built
  std::vector<PetscReal> hbuf_;          // contiguous h for the neighbour search
  std::vector<PetscReal> divv_last_, cs_last_, h_last_; // owned, from the last RHS (CD10 switch)
  std::vector<PetscReal> divB_;                         // owned div B of the last diagnostics/output pass
  std::vector<std::pair<PetscReal, PetscReal>> emag_history_;  // (t, E_mag) of each diagnostics row (-fit_growth_from)
  TS ts_ = nullptr;
  Vec U_ = nullptr;
  PetscReal time_ = 0, dt_next_ = 0, dt_stage_min_ = PETSC_MAX_REAL, dt_last_ = 0;
  PetscReal t_rhs_ = 0;  // time of the RHS evaluation in progress (for the external rates)
  PetscInt step_ = 0, output_index_ = 0;
  PetscReal next_output_ = 0;
  PetscInt64 nrhs_ = 0;
  ExternalForce ext_force_ = nullptr;
  void *ext_ctx_ = nullptr;
  ResistScheme rs_;
  ResistSolver resist_;
  std::string resist_prefix_ = "resist_";  // options prefix of the resistive KSP (module prefix + resist_)
  Mat Jts_ = nullptr;                     // TS IJacobian (IMEX path)
  EtaFunction eta_fn_ = nullptr;
  void *eta_ctx_ = nullptr;
  std::unique_ptr<ArkodeIntegrator> ark_;
  std::function<void(const PetscReal x[3], PetscReal t, PetscReal B[3])> exact_B_;
  std::vector<PetscReal> gbase_, Bnew_, du_;  // resistive work arrays
  PetscReal dt_eta_min_ = PETSC_MAX_REAL;     // smallest explicit diffusive limit seen (for the summary)
  PetscBool restarted_ = PETSC_FALSE;
  PetscBool started_ = PETSC_FALSE;  // F(y_0) evaluated (or read from the restart file)
};

}  // namespace spmhd
