// The time step: the integrator (a PETSc TS of any explicit type, the kick-drift-kick leapfrog,
// or SUNDIALS ARKODE), one step at a time with dt from the Courant, force and diffusive limits of
// the last step's RHS evaluations, then the implicit Ohmic substep where it is split off, the
// switch update, migration (TS reset when local sizes change) and the halo for the next step.
// Owns the TS, the ARKODE integrator, the time, the step count and the next step's limit.
#pragma once
#include <petscts.h>

#include <memory>

#include "core/model.hpp"
#include "integrators/arkode.hpp"
#include "integrators/block_leapfrog.hpp"
#include "resistivity/implicit.hpp"
#include "rhs/rhs.hpp"

namespace spmhd {

class Stepper {
 public:
  Stepper(Model &m, Rhs &rhs, ResistIntegration &resist) : m_(m), par_(m.par), lay_(m.lay), store_(m.store), rhs_(rhs), resist_(resist) {}
  Stepper(const Stepper &) = delete;
  Stepper &operator=(const Stepper &) = delete;
  ~Stepper();

  // The TS from -ts_* (default RK4, no adaptivity) and, with -integrator arkode (or -help), ARKODE
  // from -arkode_*; then the resistive scheme for that integrator and the RHS on the TS.
  PetscErrorCode SetFromOptions(PetscBool help);
  PetscErrorCode ChooseResistScheme();  // again after a coupling code sets eta(x)
  PetscErrorCode SetUpTS(TS ts);        // integrate with ts (a reference is kept) instead of the own TS
  PetscErrorCode Start();               // F(y_0): halo, first dt and the leapfrog's starting rate (once)
  PetscErrorCode Advance(PetscReal dt); // Step(dt), then Rebalance(false)
  // One step of at most dt: the integrator, the split Ohmic substep, the switch update and the
  // -mhd_smooth_every smoothing. The particles keep their ranks and the halo stays.
  PetscErrorCode Step(PetscReal dt);
  // Migration and a fresh halo when a particle left its rank's block or the domain (or always,
  // with force: snapshots are synchronisation points, so that a restart from one repeats the run).
  PetscErrorCode Rebalance(PetscBool force);
  PetscErrorCode Migrate();
  PetscInt64 Migrations() const { return nmigrate_; }
  // Restart: continue at (time, step) with the step limit the run had there.
  // bins: the restart read the individual steps' aux slots (a snapshot of an individual-step run);
  // without them an individual-step run starts afresh at the snapshot's time (Start).
  PetscErrorCode Resume(PetscReal time, PetscInt step, PetscReal dt_next, PetscBool bins);

  TS Ts() const { return ts_; }
  ArkodeIntegrator *Arkode() const { return ark_.get(); }
  const BlockLeapfrog *Blocks() const { return blk_.get(); }  // null unless -ts_leapfrog_individual
  PetscReal Time() const { return time_; }
  PetscInt Step() const { return step_; }
  PetscReal TimeStep() const { return dt_next_; }  // limit from the last step's RHS evaluations
  PetscReal LastStep() const { return dt_last_; }  // the step taken last (ARKODE may take less)

 private:
  PetscErrorCode AttachTS();  // the RHS function on ts_, no step or time limit (the loop stops)
  PetscErrorCode StepTS(PetscReal dt);
  PetscErrorCode StepArkode(PetscReal dt, PetscReal t_stop);
  PetscErrorCode StepBlock(PetscReal dt);
  PetscReal DtMax() const;  // the block of -ts_leapfrog_individual
  PetscErrorCode PostStep(PetscReal dt);
  PetscErrorCode CollectStageLimit();
  PetscErrorCode LeftRegion(PetscBool *left);

  Model &m_;
  const Params &par_;
  const StateLayout &lay_;
  ParticleStore &store_;
  Rhs &rhs_;
  ResistIntegration &resist_;
  TS ts_ = nullptr;
  std::unique_ptr<ArkodeIntegrator> ark_;
  std::unique_ptr<BlockLeapfrog> blk_;
  PetscReal dt_max_ = 0;  // -ts_leapfrog_dt_max (0: -output_dt, or the run's length)
  PetscReal time_ = 0, dt_next_ = 0, dt_last_ = 0;
  PetscInt step_ = 0;
  PetscInt64 nmigrate_ = 0;
  PetscBool started_ = PETSC_FALSE;  // F(y_0) evaluated (or read from the restart file)
};

}  // namespace spmhd
