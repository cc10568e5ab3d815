// What a run leaves on disk and on the terminal: snapshots (snap_NNNNN.h5 + .xmf, with the
// restart group), reading a restart snapshot back, diagnostics.csv rows, the progress line, the
// exact-solution error line and the growth-rate fit at the end. Owns the snapshot numbering, the
// next output time and the E_mag history of the fit.
#pragma once
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/model.hpp"
#include "io/snapshot.hpp"
#include "rhs/rhs.hpp"
#include "stepping/stepper.hpp"

namespace spmhd {

class Output {
 public:
  using ExactField = std::function<void(const PetscReal x[3], PetscReal t, PetscReal B[3])>;
  Output(Model &m, Rhs &rhs, Stepper &st) : m_(m), par_(m.par), lay_(m.lay), store_(m.store), rhs_(rhs), st_(st) {}
  Output(const Output &) = delete;
  Output &operator=(const Output &) = delete;

  PetscErrorCode MakeOutputDir();
  PetscErrorCode StartDiagnostics();             // diagnostics.csv with its header line
  PetscErrorCode AppendDiagnostics(PetscReal dt);
  PetscErrorCode WriteNext();                    // the next snap_NNNNN.h5
  PetscErrorCode WriteStop();                    // a restart snapshot between output times (the next name, kept)
  PetscErrorCode WriteCrash(std::string *path);  // crash_NNNNN.h5: the state that failed the state guard
  // A snapshot with its XDMF (series: and the series file); background: its files completed
  // in the background (io::BackgroundCommit), the time loop's snapshots.
  PetscErrorCode WriteSnapshot(const std::string &path, bool series = false, bool background = false);
  PetscErrorCode FinishWrites() { return commit_.Wait(m_.comm); }  // the snapshot in the background completed
  // Particles, time and output state from a snapshot (or from DIR's newest complete one), each row
  // validated as the state guard tests a step.
  PetscErrorCode ReadRestart(const std::string &file);
  PetscErrorCode ResumeDiagnostics();            // after a restart: diagnostics.csv rows up to its step
  const std::string &LastWritten() const { return last_written_; }
  PetscErrorCode Progress(double wall_start, PetscReal dt, PetscBool force);
  PetscErrorCode ExactError();                   // relative L1/L2 error of B against the setup's exact field
  PetscErrorCode ReportGrowthRate();             // -fit_growth_from
  void SetExactField(ExactField f) { exact_B_ = std::move(f); }
  PetscReal NextOutput() const { return next_output_; }
  void SetNextOutput(PetscReal t) { next_output_ = t; }

 private:
  Model &m_;
  const Params &par_;
  const StateLayout &lay_;
  ParticleStore &store_;
  Rhs &rhs_;
  Stepper &st_;
  PetscInt output_index_ = 0;
  PetscReal next_output_ = 0;
  std::vector<std::pair<PetscReal, PetscReal>> emag_history_;  // (t, E_mag) of each diagnostics row (-fit_growth_from)
  ExactField exact_B_;
  std::string last_written_;
  io::BackgroundCommit commit_;
  std::string SnapName(PetscInt index) const;
  io::SnapshotMeta Meta() const;
  void RestartFields(PetscInt n, const PetscReal *state, const PetscReal *aux, const PetscReal *rate, const PetscInt *flag,
                     std::vector<PetscReal> *flagr, std::vector<io::FieldView> *all) const;
};

}  // namespace spmhd
