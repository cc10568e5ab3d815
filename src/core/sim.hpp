// One spmhd module instance: the module object that wires the parts. It owns the model (options,
// layout, domain, particles), the RHS pipeline (src/rhs/), the implicit resistive integration
// (src/resistivity/implicit), the stepper (src/stepping/) and the output (src/io/output), reads
// the options (options.cpp), builds the initial conditions, and runs the time loop (run.cpp).
// The public C API in include/spmhd/spmhd.hpp wraps it.
#pragma once
#include <petscts.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/events.hpp"
#include "core/model.hpp"
#include "io/diagnostics.hpp"
#include "io/output.hpp"
#include "resistivity/implicit.hpp"
#include "rhs/rhs.hpp"
#include "sph/local.hpp"
#include "stepping/stepper.hpp"

namespace spmhd {

struct ExternalParticles;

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
  std::vector<PetscInt64> gid;           // global ids, where the setup gives them (else id_offset + index)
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

class Sim {
 public:
  explicit Sim(MPI_Comm comm) : m_(comm) {}
  Sim(const Sim &) = delete;
  Sim &operator=(const Sim &) = delete;

  void SetOptionsPrefix(const char *prefix) { m_.prefix = prefix ? prefix : ""; }
  const char *Prefix() const { return m_.Prefix(); }
  PetscErrorCode SetFromOptions();           // reads every option (with the options prefix); validates
  PetscErrorCode SetUp();                    // builds the initial conditions (or reads -restart)
  PetscErrorCode Run();                      // integrates to t_final with output
  PetscErrorCode SetUpTS(TS ts) { return st_.SetUpTS(ts); }
  PetscErrorCode Start() { return st_.Start(); }
  PetscErrorCode Advance(PetscReal dt) { return st_.Advance(dt); }
  PetscErrorCode ComputeRHS(PetscReal t, Vec U, Vec F) { return rhs_.Compute(t, U, F); }
  PetscErrorCode ComputeRHSFresh(PetscReal t, Vec U, Vec F) { return rhs_.ComputeFresh(t, U, F); }  // halo first rebuilt from U
  PetscErrorCode ComputeDiagnostics(Vec U, Diagnostics *d) { return spmhd::ComputeDiagnostics(m_, rhs_, U, d); }
  PetscErrorCode ComputeResistiveRHS(Vec U, Vec G) { return resist_.ResidualRHS(U, G); }
  PetscErrorCode AssembleResistive(Vec U, PetscReal a, PetscReal b, Mat A) { return resist_.Assemble(U, a, b, A); }
  PetscErrorCode SetEtaFunction(EtaFunction f, void *ctx);  // eta(x) from a coupling code (after SetFromOptions)
  PetscErrorCode CreateStateVec(Vec *U) { return m_.CreateStateVec(U); }
  PetscErrorCode DestroyStateVec(Vec *U) { return m_.DestroyStateVec(U); }
  PetscErrorCode BuildHalo() { return rhs_.BuildHalo(); }
  PetscErrorCode WriteSnapshot(const std::string &path) { return out_.WriteSnapshot(path); }
  void SetExternalForce(ExternalForce f, void *ctx) { rhs_.SetExternalForce(f, ctx); }
  // Particles from a coupling code (-setup caller, before SetFromOptions).
  void SetExternalParticles(std::shared_ptr<const ExternalParticles> p) {
    external_ = std::move(p);
    m_.setup = "caller";
  }

  // Access for the coupling API, tests and output.
  MPI_Comm Comm() const { return m_.comm; }
  const Params &Par() const { return m_.par; }
  const StateLayout &Layout() const { return m_.lay; }
  const Domain &Dom() const { return m_.dom; }
  ParticleStore &Store() { return m_.store; }
  const LocalParticles &Local() { return rhs_.Local(); }
  const RunControl &Control() const { return m_.ctl; }
  TS Ts() const { return st_.Ts(); }
  PetscReal Time() const { return st_.Time(); }
  PetscReal TimeStep() const { return st_.TimeStep(); }
  PetscInt Step() const { return st_.Step(); }
  PetscInt64 RhsEvaluations() const { return rhs_.Evaluations(); }
  int StopSignal() const { return stop_signal_; }  // the signal that ended the last Run early (0: none)

 private:
  PetscErrorCode InsertInitialConditions(const InitialConditions &ic);

  Model m_;
  // Short names of the model's parts for the options and set-up code.
  MPI_Comm comm_{m_.comm};
  Params &par_{m_.par};
  StateLayout &lay_{m_.lay};
  Domain &dom_{m_.dom};
  RunControl &ctl_{m_.ctl};
  ParticleStore &store_{m_.store};
  Rhs rhs_{m_};
  ResistIntegration resist_{m_, rhs_};
  Stepper st_{m_, rhs_, resist_};
  Output out_{m_, rhs_, st_};
  PetscBool restarted_ = PETSC_FALSE;
  std::shared_ptr<const ExternalParticles> external_;  // SpmhdSetParticles
  int stop_signal_ = 0;
};

}  // namespace spmhd
