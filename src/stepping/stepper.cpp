#include "stepping/stepper.hpp"

#include <algorithm>

#include "core/events.hpp"
#include "core/guards.hpp"
#include "integrators/leapfrog.hpp"
#include "integrators/ts_options.hpp"
#include "kinematic/kinematic.hpp"
#include "sph/switches.hpp"

namespace spmhd {

namespace {
PetscErrorCode RHSFunction(TS ts, PetscReal t, Vec U, Vec F, void *ctx) {
  PetscFunctionBegin;
  PetscCall(((Rhs *)ctx)->Compute(t, U, F));
  PetscFunctionReturn(0);
}
}  // namespace

Stepper::~Stepper() {
  ark_.reset();
  if (ts_) (void)TSDestroy(&ts_);
}

PetscErrorCode Stepper::SetFromOptions(PetscBool help) {
  PetscFunctionBegin;
  // The TS reads its own options (-ts_type, ...). Default: RK4 with no adaptivity (dt from CFL).
  // The loop owns the step count and the end time: -ts_max_steps and friends are refused.
  PetscCall(TSRefuseLoopOptions(m_.comm, m_.Prefix()));
  PetscBool ts_type_set;
  PetscCall(PetscOptionsHasName(nullptr, m_.Prefix(), "-ts_type", &ts_type_set));
  PetscCheck(!ts_type_set || m_.ctl.integrator == "ts", m_.comm, PETSC_ERR_ARG_INCOMP,
             "-ts_type has no effect with -integrator arkode (choose the ARKODE method with -arkode_mode and its tables)");
  PetscCall(TSDestroy(&ts_));
  PetscCall(TSCreate(m_.comm, &ts_));
  PetscCall(TSSetOptionsPrefix(ts_, m_.Prefix()));
  PetscCall(TSSetProblemType(ts_, TS_NONLINEAR));
  PetscCall(TSSetType(ts_, TSRK));
  PetscCall(TSRKSetType(ts_, TSRK4));
  PetscCall(TSSetFromOptions(ts_));
  {
    TSAdapt adapt;  // the loop sets each step (-ts_adapt_* refused above)
    PetscCall(TSGetAdapt(ts_, &adapt));
    PetscCall(TSAdaptSetType(adapt, TSADAPTNONE));
  }
  PetscBool leapfrog;
  PetscCall(PetscObjectTypeCompare((PetscObject)ts_, TSLEAPFROG, &leapfrog));
  PetscCheck(!leapfrog || par_.kin.flow == KinematicFlow::None, m_.comm, PETSC_ERR_ARG_INCOMP,
             "-kinematic_flow needs a TS that integrates dx/dt from the RHS (-ts_type leapfrog drifts with the state velocity)");
  {
    PetscBool individual = PETSC_FALSE, limiter = PETSC_TRUE, set_dt = PETSC_FALSE, set_lim = PETSC_FALSE;
    dt_max_ = 0;
    PetscOptionsBegin(m_.comm, m_.Prefix(), "Individual time steps (-ts_type leapfrog)", "TS");
    PetscCall(PetscOptionsBool("-ts_leapfrog_individual", "Individual power-of-two time-step bins, kick-drift-kick (Price et al. 2018, sec. 2.3.4)", "",
                               individual, &individual, nullptr));
    PetscCall(PetscOptionsReal("-ts_leapfrog_dt_max", "Step of bin 0, the block length (0: -output_dt, or the run's length)", "", dt_max_, &dt_max_, &set_dt));
    PetscCall(PetscOptionsBool("-ts_leapfrog_limiter", "Saitoh & Makino (2009) limiter: neighbours' steps within a factor 4, woken at once", "", limiter,
                               &limiter, &set_lim));
    PetscOptionsEnd();
    blk_.reset();
    if (individual && !help) {
      PetscCheck(leapfrog, m_.comm, PETSC_ERR_ARG_INCOMP, "-ts_leapfrog_individual needs -ts_type leapfrog");
      PetscCheck(m_.ctl.integrator == "ts", m_.comm, PETSC_ERR_ARG_INCOMP, "-ts_leapfrog_individual needs -integrator ts -ts_type leapfrog");
      PetscCheck(par_.av_switch != AvSwitch::CD10, m_.comm, PETSC_ERR_SUP,
                 "-ts_leapfrog_individual with -av_switch cd10 is not supported (its switch update is per global step); use mm97 or none");
      // The potentials' field pass takes the active particles; an inactive one shows the B of its last
      // evaluation. The variational force and the smoothing of B need every neighbour's fresh field.
      PetscCheck(!par_.mhd.on || par_.mhd.formulation != Formulation::VectorPotential || (par_.mhd.vp_force != VpForce::Variational && !par_.mhd.vp_smooth),
                 m_.comm, PETSC_ERR_SUP,
                 "-ts_leapfrog_individual with -mhd_vp_force variational or -mhd_vp_smooth is not supported (they need every neighbour's field at each evaluation); use the default force and no smoothing");
      PetscCheck(dt_max_ >= 0, m_.comm, PETSC_ERR_ARG_OUTOFRANGE, "-ts_leapfrog_dt_max %g must not be negative (0: -output_dt)", (double)dt_max_);
      blk_ = std::make_unique<BlockLeapfrog>(m_, rhs_, limiter);
    }
    PetscCheck(individual || help || (!set_dt && !set_lim), m_.comm, PETSC_ERR_ARG_INCOMP,
               "-ts_leapfrog_dt_max and -ts_leapfrog_limiter need -ts_leapfrog_individual");
  }
  rhs_.SetHaloSteps(blk_ ? 4 : m_.ctl.migrate_margin > 0 ? 2 : 1);
  ark_.reset();
  if (m_.ctl.integrator == "arkode" || help) {
    ark_ = std::make_unique<ArkodeIntegrator>(&rhs_, &resist_);
    PetscCall(ark_->SetFromOptions(m_.comm, m_.Prefix()));
    if (m_.ctl.integrator != "arkode") ark_.reset();
  }
  PetscCall(ChooseResistScheme());
  PetscCheck(!blk_ || !(resist_.Scheme().split || resist_.Scheme().imex), m_.comm, PETSC_ERR_SUP,
             "-ts_leapfrog_individual with -mhd_eta_implicit is not supported (the implicit Ohmic solve takes every particle at one time); use the explicit Ohmic term");
  PetscFunctionReturn(0);
}

// The halo's margin is the step the run had there: with individual steps, the finest bin's (as
// the run that wrote the snapshot had it), so that the restarted run repeats it to the last bit.
PetscErrorCode Stepper::Resume(PetscReal time, PetscInt step, PetscReal dt_next, PetscBool bins) {
  PetscFunctionBegin;
  time_ = time;
  step_ = step;
  dt_next_ = dt_next;
  rhs_.SetStepHint(dt_next);
  if (blk_ && !bins) PetscFunctionReturn(0);  // a global-step snapshot: Start evaluates every particle and sets the bins
  if (blk_) {
    PetscCall(blk_->ResumeBins());
    rhs_.SetStepHint(blk_->FinestStep());
  }
  started_ = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscReal Stepper::DtMax() const {
  if (dt_max_ > 0) return dt_max_;
  return m_.ctl.output_dt > 0 ? m_.ctl.output_dt : m_.ctl.t_final - time_;
}

PetscErrorCode Stepper::ChooseResistScheme() {
  PetscFunctionBegin;
  PetscCall(resist_.Choose(ts_, ark_ ? (int)ark_->GetMode() : -1));
  PetscCall(AttachTS());
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::Migrate() {
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(ev.migrate, 0, 0, 0, 0));
  PetscBool changed;
  PetscCall(store_.Migrate(&changed));
  ++nmigrate_;
  if (changed && ts_) PetscCall(TSReset(ts_));
  if (ark_) ark_->NoteReordered();
  PetscCall(PetscLogEventEnd(ev.migrate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::AttachTS() {
  PetscFunctionBegin;
  if (!ark_) PetscCall(TSCheckType(ts_, resist_.Scheme().imex));
  PetscCall(TSSetRHSFunction(ts_, nullptr, RHSFunction, &rhs_));
  if (resist_.Scheme().imex && !ark_) PetscCall(resist_.AttachIFunction(ts_));
  PetscCall(TSSetMaxSteps(ts_, PETSC_MAX_INT));
  PetscCall(TSSetMaxTime(ts_, 1e300));
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::SetUpTS(TS ts) {
  PetscFunctionBegin;
  PetscCheck(ts_, m_.comm, PETSC_ERR_ORDER, "SpmhdSetUpTS() needs SpmhdSetFromOptions() first");
  PetscCall(PetscObjectReference((PetscObject)ts));
  PetscCall(TSDestroy(&ts_));
  ts_ = ts;
  PetscCall(AttachTS());
  PetscFunctionReturn(0);
}

// The smallest limit of this step's RHS evaluations over all ranks becomes the next step.
PetscErrorCode Stepper::CollectStageLimit() {
  PetscFunctionBegin;
  PetscReal dt = rhs_.StageLimit();
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dt, 1, MPIU_REAL, MPI_MIN, m_.comm));
  dt_next_ = dt;
  rhs_.SetStepHint(dt_next_);
  PetscFunctionReturn(0);
}

// F(y_0) into the swarm field "rate": sets the first dt and the leapfrog's starting rate.
PetscErrorCode Stepper::Start() {
  PetscFunctionBegin;
  if (started_) PetscFunctionReturn(0);
  PetscCheck(store_.swarm, m_.comm, PETSC_ERR_ORDER, "SpmhdSetUp() must come before the first step");
  SwarmFieldVec U, Rv;
  dt_next_ = 0;
  rhs_.SetStepHint(0);
  PetscCall(rhs_.BuildHalo());
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscCall(Rv.Create(store_.swarm, fields::kRate));
  rhs_.ResetStageLimit();
  if (blk_) PetscCall(blk_->FirstRates(time_, U, Rv));
  else PetscCall(rhs_.Compute(time_, U, Rv));
  PetscCall(Rv.Destroy());
  PetscCall(U.Destroy());
  PetscCall(CollectStageLimit());
  if (blk_) {
    PetscCall(blk_->StartBins(DtMax()));
    dt_next_ = DtMax();
    rhs_.SetStepHint(blk_->FinestStep());
  }
  started_ = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::Advance(PetscReal dt) {
  PetscFunctionBegin;
  PetscCall(Step(dt));
  PetscCall(Rebalance(PETSC_FALSE));
  PetscFunctionReturn(0);
}

// One step of at most dt (ARKODE's error controller may take less: dt_last_ is the step taken),
// the implicit Ohmic substep when it is split off, the switch update and the smoothing.
PetscErrorCode Stepper::Step(PetscReal dt) {
  PetscFunctionBegin;
  if (ark_) PetscCall(StepArkode(dt, time_ + dt));
  else if (blk_) PetscCall(StepBlock(dt));
  else PetscCall(StepTS(dt));
  dt = dt_last_;
  if (resist_.Scheme().split) PetscCall(resist_.Substep(dt));
  PetscCall(PostStep(dt));
  const bool smooth = par_.mhd.smooth_every > 0 && step_ % par_.mhd.smooth_every == 0;
  if (smooth) PetscCall(rhs_.SmoothMagneticField());
  // The state changed outside the integrator: ARKODE restarts from it.
  if (ark_ && (resist_.Scheme().split || par_.kin.flow != KinematicFlow::None || smooth)) ark_->NoteReordered();
  PetscFunctionReturn(0);
}

// Some owned particle lies farther than -migrate_margin (a fraction of the smallest DMDA cell)
// outside this rank's block of cells (on a periodic axis, that includes leaving the box).
PetscErrorCode Stepper::LeftRegion(PetscBool *left) {
  PetscFunctionBegin;
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  SwarmField<PetscReal> st;
  PetscCall(st.Get(store_.swarm, fields::kState));
  PetscReal exc = rhs_.Excursion(st.data(), n);
  PetscCall(st.Restore());
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &exc, 1, MPIU_REAL, MPI_MAX, m_.comm));
  PetscReal cell = PETSC_MAX_REAL;
  for (int d = 0; d < par_.dim; ++d) cell = std::min(cell, store_.CellSize(d));
  *left = exc > m_.ctl.migrate_margin * cell ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::Rebalance(PetscBool force) {
  PetscFunctionBegin;
  // -migrate_margin 0 (default): every step, so that the state after any step determines the run
  // to the last bit (a restart from any snapshot, -max_steps or signal repeats it).
  PetscBool left = force || m_.ctl.migrate_margin == 0 ? PETSC_TRUE : PETSC_FALSE;
  if (!left) PetscCall(LeftRegion(&left));
  if (!left) PetscFunctionReturn(0);
  PetscCall(Migrate());
  PetscCall(rhs_.BuildHalo());  // for the next step and for whatever reads the particles before it
  PetscFunctionReturn(0);
}

// One step of the TS on the zero-copy state Vec.
PetscErrorCode Stepper::StepTS(PetscReal dt) {
  PetscFunctionBegin;
  SwarmFieldVec U, R;
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscBool lf;
  PetscCall(PetscObjectTypeCompare((PetscObject)ts_, TSLEAPFROG, &lf));
  if (lf) {
    PetscCall(TSLeapfrogSetLayout(ts_, lay_.nvar, lay_.ix, lay_.iv, par_.dim));
    PetscCall(R.Create(store_.swarm, fields::kRate));
    PetscCall(TSLeapfrogSetRate(ts_, R));
  }
  if (resist_.Scheme().imex) PetscCall(resist_.SizeJacobian(ts_, U));
  PetscCall(TSSetSolution(ts_, U));
  PetscCall(TSSetTime(ts_, time_));
  PetscCall(TSSetTimeStep(ts_, dt));
  PetscCall(TSSetStepNumber(ts_, step_));
  rhs_.ResetStageLimit();
  PetscCall(TSStep(ts_));
  TSConvergedReason reason;
  PetscCall(TSGetConvergedReason(ts_, &reason));
  PetscCheck(reason >= 0, m_.comm, PETSC_ERR_CONV_FAILED, "TS step %" PetscInt_FMT " failed (%s)", step_, TSConvergedReasons[reason]);
  PetscCall(TSGetTime(ts_, &time_));
  if (lf) {
    PetscCall(TSLeapfrogSetRate(ts_, nullptr));
    PetscCall(R.Destroy());
  }
  PetscCall(U.Destroy());
  PetscCall(CollectStageLimit());
  dt_last_ = dt;
  ++step_;
  PetscFunctionReturn(0);
}

// One block of individual time steps: every particle synchronised at time_ + dt.
PetscErrorCode Stepper::StepBlock(PetscReal dt) {
  PetscFunctionBegin;
  rhs_.ResetStageLimit();
  PetscCall(blk_->Block(time_, dt));
  time_ += dt;
  dt_last_ = dt;
  ++step_;
  dt_next_ = DtMax();
  rhs_.SetStepHint(blk_->FinestStep());
  PetscFunctionReturn(0);
}

// One ARKODE step (it may take less than dt when its error controller asks for it).
PetscErrorCode Stepper::StepArkode(PetscReal dt, PetscReal t_stop) {
  PetscFunctionBegin;
  SwarmFieldVec U;
  PetscCall(U.Create(store_.swarm, fields::kState));
  rhs_.ResetStageLimit();
  PetscReal t_new;
  PetscCall(ark_->Step(U, time_, dt, t_stop, &t_new));
  PetscCall(U.Destroy());
  PetscCall(CollectStageLimit());
  dt_last_ = t_new - time_;
  time_ = t_new;
  ++step_;
  PetscFunctionReturn(0);
}

PetscErrorCode Stepper::PostStep(PetscReal dt) {
  PetscFunctionBegin;
  if (par_.kin.flow != KinematicFlow::None) {
    // the state's v follows the prescribed flow at the new positions (output, diagnostics, leapfrog drift)
    SwarmField<PetscReal> st;
    PetscInt n;
    PetscCall(store_.LocalSize(&n));
    PetscCall(st.Get(store_.swarm, fields::kState));
    KinematicSetVelocities(par_.kin, lay_, n, st.data());
    PetscCall(st.Restore());
  }
  if (par_.av_switch == AvSwitch::CD10) {
    SwarmField<PetscReal> aux;
    PetscCall(aux.Get(store_.swarm, fields::kAux));
    ViscosityPostStep(par_, (PetscInt)rhs_.DivvLast().size(), dt, rhs_.DivvLast().data(), rhs_.Local().curlv.data(), rhs_.CsLast().data(),
                      rhs_.HLast().data(), lay_.naux, aux.data());
    PetscCall(aux.Restore());
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
