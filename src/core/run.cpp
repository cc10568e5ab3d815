// The time loop: steps to -t_final (or -max_steps) with the step from the stepper, clipped to
// the next output time, a diagnostics row every -diag_every steps, snapshots at -output_dt, the
// progress line, and the run summary.
#include <petsctime.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <string>

#include "core/sim.hpp"
#include "stepping/run_guard.hpp"

namespace spmhd {

PetscErrorCode Sim::Run() {
  PetscFunctionBegin;
  PetscCall(out_.MakeOutputDir());
  {
    TSType tstype;
    PetscMPIInt size;
    PetscCall(TSGetType(st_.Ts(), &tstype));
    PetscCallMPI(MPI_Comm_size(comm_, &size));
    PetscCall(PetscPrintf(comm_, "spmhd: setup %s, %" PetscInt64_FMT " particles, dim %" PetscInt_FMT ", %d ranks, integrator %s, t = %g to %g\n",
                          m_.setup.c_str(), store_.GlobalCount(), par_.dim, (int)size, st_.Arkode() ? "arkode" : tstype, (double)st_.Time(),
                          (double)ctl_.t_final));
  }
  RunGuard guard(m_);  // state guard, SIGTERM/SIGINT and -max_walltime
  PetscCall(guard.Install());
  if (!restarted_) {
    PetscCall(st_.Start());
    PetscCall(out_.StartDiagnostics());
    PetscCall(out_.AppendDiagnostics(0));
    // The next output time first: the snapshot records where the run goes on (a restart repeats it).
    out_.SetNextOutput(ctl_.output_dt > 0 ? st_.Time() + ctl_.output_dt : ctl_.t_final);
    PetscCall(out_.WriteNext());
  } else {
    PetscCall(st_.Start());  // nothing unless the restart left the start to it (a global-step snapshot into individual steps)
    PetscCall(out_.ResumeDiagnostics());
  }
  PetscCheck(st_.TimeStep() > 0 && std::isfinite(st_.TimeStep()), comm_, PETSC_ERR_FP, "time step is not positive (dt = %g)", (double)st_.TimeStep());
  PetscLogDouble wall0;
  PetscCall(PetscTime(&wall0));
  const PetscInt step0 = st_.Step();
  PetscReal dt_max = 0;  // largest step taken (for the resistivity line of the summary)
  const PetscReal eps = 1e-12 * std::max((PetscReal)1, ctl_.t_final);
  PetscCall(PetscLogStagePush(ev.stage_step));
  PetscCall(rhs_.BuildHalo());
  const PetscReal dt_start = st_.TimeStep();
  PetscBool stop = PETSC_FALSE, wrote = PETSC_FALSE;  // stop: a signal or -max_walltime; wrote: this step wrote a snapshot
  while (st_.Time() < ctl_.t_final - eps && st_.Step() - step0 < ctl_.max_steps && !stop) {
    // A run that went unstable shows it in its time step: stop with the last good snapshot kept.
    PetscCheck(std::isfinite(st_.TimeStep()) && st_.TimeStep() > 1e-8 * dt_start, comm_, PETSC_ERR_FP,
               "time step collapsed to %g at t = %g, step %" PetscInt_FMT " (started at %g): the run went unstable; the last good snapshot is in %s",
               (double)st_.TimeStep(), (double)st_.Time(), st_.Step(), (double)dt_start, ctl_.output_dir.c_str());
    PetscReal dt = std::min(st_.TimeStep(), ctl_.t_final - st_.Time());
    const PetscReal next_output = out_.NextOutput();
    if (next_output > st_.Time() && next_output - st_.Time() < dt) dt = next_output - st_.Time();
    PetscCall(st_.Step(dt));
    dt = st_.LastStep();
    dt_max = std::max(dt_max, dt);
    PetscBool bad;
    PetscCall(guard.Check(rhs_.Local(), &bad, &stop));
    if (bad) {
      std::string crash;
      PetscCall(out_.WriteCrash(&crash));
      SETERRQ(comm_, PETSC_ERR_FP, "state guard: %s after step %" PetscInt_FMT " at t = %.10g; that state is in %s, the earlier snapshots are kept in %s",
              guard.Bad().Describe().c_str(), st_.Step(), (double)st_.Time(), crash.c_str(), ctl_.output_dir.c_str());
    }
    // The row before migration: the last pass still matches the particles' order and positions.
    if (st_.Step() % ctl_.diag_every == 0) PetscCall(out_.AppendDiagnostics(dt));
    const bool done = st_.Time() >= ctl_.t_final - eps;
    const bool snap = st_.Time() >= out_.NextOutput() - eps || done;
    const bool last = snap || st_.Step() - step0 >= ctl_.max_steps || stop;
    // The snapshot before migration, so that it takes the density of the step's last pass
    // (Rhs::PrepareLocal; the file holds the particles in id order either way).
    wrote = snap ? PETSC_TRUE : PETSC_FALSE;
    if (snap) {
      PetscReal next = out_.NextOutput();
      while (next <= st_.Time() + eps && ctl_.output_dt > 0) next += ctl_.output_dt;
      if (ctl_.output_dt == 0) next = ctl_.t_final;
      out_.SetNextOutput(next);
      PetscCall(PetscLogStagePop());
      PetscCall(out_.WriteNext());
      PetscCall(PetscLogStagePush(ev.stage_step));
    }
    // Snapshots (and the last step) are synchronisation points: migration and a fresh halo, as a
    // restart from them has, so that the restarted run repeats this one bit for bit.
    PetscCall(st_.Rebalance(last ? PETSC_TRUE : PETSC_FALSE));
    PetscCall(out_.Progress(wall0, dt, done ? PETSC_TRUE : PETSC_FALSE));
  }
  PetscCall(PetscLogStagePop());
  PetscCall(out_.FinishWrites());  // (in the loop's time)
  const bool early = st_.Time() < ctl_.t_final - eps;
  if (early && (stop || st_.Step() - step0 >= ctl_.max_steps)) {
    // Stopped by -max_steps, a signal or -max_walltime: keep the state so that -restart continues from here.
    if (!wrote) PetscCall(out_.WriteStop());
    if (!stop) PetscCall(PetscPrintf(comm_, "stopped after -max_steps %" PetscInt_FMT " at t = %g\n", ctl_.max_steps, (double)st_.Time()));
  }
  stop_signal_ = early && stop ? guard.Signal() : 0;
  PetscLogDouble wall1;
  PetscCall(PetscTime(&wall1));
  ArkodeIntegrator *ark = st_.Arkode();
  if (ark) PetscCall(ark->PrintStats(comm_));
  PetscInt ts_lin = 0;
  if (!ark) PetscCall(TSGetKSPIterations(st_.Ts(), &ts_lin));
  PetscCall(PetscPrintf(comm_, "run summary: %" PetscInt_FMT " steps, %" PetscInt64_FMT " RHS evaluations, %" PetscInt64_FMT
                        " implicit resistive solves, %" PetscInt64_FMT " linear iterations, %.3f s\n",
                        st_.Step() - step0, rhs_.Evaluations(), resist_.Solver().Solves(), resist_.Solver().Iterations() + ts_lin, (double)(wall1 - wall0)));
  PetscInt64 hit[3] = {rhs_.HIterations(), rhs_.HSolves(), rhs_.ForcePairs()};
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, hit, 3, MPIU_INT64, MPI_SUM, comm_));
  PetscCall(PetscPrintf(comm_, "neighbour lists: %" PetscInt64_FMT " builds, %" PetscInt64_FMT " halo builds, %" PetscInt64_FMT " migrations; %.2f h-rho Newton iterations per particle and pass; %" PetscInt64_FMT " force pairs\n",
                        rhs_.ListBuilds(), rhs_.HaloBuilds(), st_.Migrations(), hit[1] ? (double)hit[0] / (double)hit[1] : 0.0, hit[2]));
  if (st_.Blocks()) PetscCall(st_.Blocks()->PrintStats(comm_));
  if (resist_.Scheme().on && st_.Step() > step0) {
    PetscReal dte = rhs_.ExplicitDiffusiveLimit();
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dte, 1, MPIU_REAL, MPI_MIN, comm_));
    PetscCall(PetscPrintf(comm_, "resistivity: explicit diffusive limit %.6e, largest step %.6e (%.2f times the limit)\n", (double)dte,
                          (double)dt_max, (double)(dt_max / dte)));
  }
  if (early && stop) {
    const char *why = guard.Signal() == SIGTERM ? "SIGTERM" : guard.Signal() == SIGINT ? "SIGINT" : "-max_walltime";
    SETERRQ(comm_, PETSC_ERR_SIG, "stopped by %s after step %" PetscInt_FMT " at t = %.10g; restart snapshot %s (continue with -restart %s)", why,
            st_.Step(), (double)st_.Time(), out_.LastWritten().c_str(), ctl_.output_dir.c_str());
  }
  PetscCall(out_.ExactError());
  if (ctl_.fit_growth_from >= 0) PetscCall(out_.ReportGrowthRate());
  PetscFunctionReturn(0);
}

}  // namespace spmhd
