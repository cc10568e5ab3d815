// The SPMHD right-hand side F(U) at time t, and everything one evaluation needs and leaves:
// the halo of ghost particles (built per migration, checked per evaluation), the neighbour list
// (built once per evaluation, or reused while the particles stay within its skin), the local
// working set (owned + ghosts: state, density-pass quantities, B, psi), the density pass with the
// h iteration, the field formulation, the force pass, the switches' and the Ohmic rates, the
// external rates of a coupling code and the time-step limits of the evaluation. Diagnostics and
// output read the quantities of the last pass through Local() and List().
#pragma once
#include <petscvec.h>

#include <algorithm>
#include <vector>

#include "core/model.hpp"
#include "neighbours/neighbour_list.hpp"
#include "parallel/halo.hpp"
#include "resistivity/ohmic.hpp"
#include "sph/force.hpp"
#include "sph/local.hpp"

namespace spmhd {

// Rates a coupling code adds after the SPH rates at time t.
using ExternalForce = PetscErrorCode (*)(void *ctx, PetscReal t, PetscInt n, const StateLayout &lay, const PetscReal *state,
                                         const PetscReal *mass, PetscReal *rates);

class Rhs {
 public:
  explicit Rhs(Model &m) : m_(m), comm_(m.comm), par_(m.par), lay_(m.lay), store_(m.store), grid_lo_(m.grid_lo) {}
  Rhs(const Rhs &) = delete;
  Rhs &operator=(const Rhs &) = delete;

  // F(U) at time t into F (owned particles' rates, nvar each).
  PetscErrorCode Compute(PetscReal t, Vec U, Vec F);
  // F(U) at time t for the owned particles marked in active only (individual time steps): the
  // others keep their rates in F and act on the marked ones with their state in U and the h and
  // density of their last evaluation (aux). Each evaluated particle's own step limit goes to aux.
  // The field must be -mhd_formulation b (the potentials' field pass runs over every particle; the
  // stepper refuses them with -ts_leapfrog_individual).
  PetscErrorCode ComputeActive(PetscReal t, Vec U, Vec F, const std::vector<char> *active);
  // Saitoh & Makino (2009) limiter over the pairs of the last evaluation: need_i >= k_j - gap and
  // need_j >= k_i - gap for each particle i it evaluated and each neighbour j (k, need: owned).
  PetscErrorCode NeighbourBinBound(const PetscReal *k_owned, PetscReal gap, PetscReal *need_owned);
  // Individual time steps: each owned particle's bin and the step it completes at the coming
  // evaluation (0 when inactive), two reals each, read by ComputeActive (null: no bins). With the
  // artificial conductivity, the evaluation then leaves it out of the rates and in UExchange()
  // the change of u of each owned particle from the conduction over the steps that end now
  // (ForcePass, uimp), which the caller adds to u at once.
  void SetStepBins(const PetscReal *kb_owned) { kb_owned_ = kb_owned; }
  // Individual time steps: the coming evaluation takes each owned particle's slots other than its
  // position as yh + w F (yh: the state after its opening kick, w: per particle, F: the rates Vec
  // before the evaluation), so that the caller drifts the positions only (null: from U).
  void SetPredictor(const PetscReal *yh, const PetscReal *w) { pred_yh_ = yh, pred_w_ = w; }
  // The predictor of one particle into y: y_c = yh_c + w f_c on every slot but the position's.
  static void Predict(const StateLayout &lay, const PetscReal *yh, PetscReal w, const PetscReal *f, PetscReal *y) {
    for (PetscInt c = 0; c < lay.nvar; ++c)
      if (c < lay.ix || c >= lay.ix + 3) y[c] = yh[c] + w * f[c];
  }
  const std::vector<PetscReal> &UExchange() const { return uimp_; }
  // The same with the halo first rebuilt from U (a caller's state that the halo may not cover).
  PetscErrorCode ComputeFresh(PetscReal t, Vec U, Vec F);
  // Density pass and field at U only (no rates; h guesses kept), for output and diagnostics.
  PetscErrorCode Density(Vec U);
  // Density pass at U unless the last one was at this very Vec in this very state (an implicit
  // stage asks for F(U) and the Jacobian at U one after the other).
  PetscErrorCode PrepareAt(Vec U);
  // Halo for the particles as they are in the swarm (after a migration or a restart).
  PetscErrorCode BuildHalo();
  // hcov (stride hstride, one per owned particle): an h the halo must also cover, beside aux's (the
  // h guesses of an evaluation); rates: the rates before the evaluation, whose velocities are then
  // the predictor's (SetPredictor).
  PetscErrorCode BuildHaloFrom(const PetscReal *state, const PetscReal *aux, const PetscReal *hcov = nullptr, PetscInt hstride = 1,
                               const PetscReal *rates = nullptr);
  // -mhd_smooth_every: B <- kernel average of B on the swarm state.
  PetscErrorCode SmoothMagneticField();

  // The step the next halo must cover (its width includes the distance particles close in it).
  void SetStepHint(PetscReal dt) { dt_hint_ = dt; }
  // Steps a halo is to serve (1 when it is rebuilt every step, more when migration waits).
  void SetHaloSteps(PetscReal steps) { halo_steps_ = steps; }
  // Smallest Courant/force/diffusive limit over the evaluations since ResetStageLimit (this rank).
  void ResetStageLimit() { dt_stage_min_ = PETSC_MAX_REAL; }
  PetscReal StageLimit() const { return dt_stage_min_; }
  PetscReal ExplicitDiffusiveLimit() const { return dt_eta_min_; }
  void NoteDiffusiveLimit(PetscReal dt) { dt_eta_min_ = std::min(dt_eta_min_, dt); }
  PetscInt64 Evaluations() const { return nrhs_; }
  PetscInt64 ListBuilds() const { return nlist_builds_; }
  PetscInt64 HaloBuilds() const { return nhalo_builds_; }
  PetscInt64 ForcePairs() const { return npairs_; }  // pairs of every force pass (ForceResult::npairs; this rank)
  // Newton iterations of the h-rho solve summed over particles and passes, and those particles' count (this rank).
  PetscInt64 HIterations() const { return nh_iter_; }
  PetscInt64 HSolves() const { return nh_solve_; }
  void SetExternalForce(ExternalForce f, void *ctx) { ext_force_ = f; ext_ctx_ = ctx; }
  void SetEtaFunction(EtaFunction f, void *ctx) { eta_fn_ = f; eta_ctx_ = ctx; }
  bool HasEtaFunction() const { return eta_fn_ != nullptr; }
  // Which Ohmic terms the RHS carries (set by the resistive integration's choice).
  void SetResistScheme(const ResistScheme &rs) { rs_ = rs; }
  // The next pass builds a fresh neighbour list.
  void DropList() { nl_valid_ = PETSC_FALSE; }

  // What the last pass left: the local working set, its neighbour list and the halo.
  LocalParticles &Local() { return lp_; }
  const NeighbourList &List() const { return nl_; }
  const Halo &Ghosts() const { return halo_; }
  // Owned div v, sound speed and h of the last evaluation (-av_switch cd10: its switch update).
  const std::vector<PetscReal> &DivvLast() const { return divv_last_; }
  const std::vector<PetscReal> &CsLast() const { return cs_last_; }
  const std::vector<PetscReal> &HLast() const { return h_last_; }
  // div B_i of the last force pass (owned; -mhd_formulation b), or null when the last pass had none.
  const PetscReal *DivBLast() const { return divB_valid_ ? divB_last_.data() : nullptr; }
  // The last pass was taken at the owned positions of u (n particles): its rho, h and list hold there.
  bool SawPositions(const PetscReal *u, PetscInt n) const;
  // Largest distance of an owned particle (state s, n particles) outside this rank's block.
  PetscReal Excursion(const PetscReal *s, PetscInt n) const;

 private:
  PetscErrorCode PrepareLocal(const PetscReal *u, PetscBool for_output, PetscReal *rates, const std::vector<char> *active = nullptr);
  // What PrepareLocal fills the owned rows of lp_ from: the state, the fields aux, m and flag.
  struct RowSource {
    const PetscReal *u, *aux, *mass;
    const PetscInt *flag;
    const PetscReal *rates;  // the rates before the evaluation (SetPredictor)
  };
  PetscErrorCode GatherActive(const std::vector<char> &active, const RowSource &src);
  void CopyActive(bool to_lp, bool fields = false);
  PetscErrorCode SyncGhostQ(const std::vector<char> *active, const RowSource &src);
  PetscReal HGuess(const PetscReal *a, bool act) const;
  PetscReal InactiveGrowth(const PetscReal *a) const;
  void FillOwnedRow(PetscInt p, const RowSource &src, PetscReal h, bool act);
  PetscErrorCode HaloValid(PetscReal hmax_local, PetscReal slack_local, PetscReal wide_local, PetscReal disp, PetscReal exc, PetscBool *valid,
                           PetscBool *nonfinite);
  PetscReal HaloSlack(PetscInt p, PetscReal h) const { return halo_reach_[p] - halo_rsk_ * h; }
  bool WideInHalo(PetscInt p) const { return halo_reach_[p] > halo_rwide_; }  // (a halo with reaches)
  PetscErrorCode HDiverges(int pass, PetscInt64 outgrown);
  PetscErrorCode NonFiniteState(const PetscReal *u, PetscBool for_output, PetscReal *rates);
  PetscErrorCode BuildNeighbours(const LocalParticles &L);
  PetscErrorCode MagneticFieldLocal(bool compact);

  Model &m_;
  MPI_Comm comm_;
  const Params &par_;
  const StateLayout &lay_;
  ParticleStore &store_;
  const std::array<PetscReal, 3> &grid_lo_;
  ResistScheme rs_;
  Halo halo_;
  NeighbourList nl_;
  PetscBool nl_valid_ = PETSC_FALSE;     // nl_ was built since the halo was built (ghost slots unchanged)
  PetscInt64 prep_id_ = -1;              // Vec (id, state) that lp_ was last prepared at by PrepareAt
  PetscObjectState prep_state_ = -1;
  LocalParticles lp_;
  // Individual time steps: the active set (active owned particles first, then the particles of
  // lp_ that can pair with one of them), perm_[c] the lp_ slot of its slot c, its rates and each
  // particle's own step limit.
  LocalParticles lc_;
  std::vector<PetscInt> perm_;
  std::vector<PetscReal> rates_c_, dt_each_;
  const PetscReal *kb_owned_ = nullptr;   // SetStepBins
  const PetscReal *pred_yh_ = nullptr, *pred_w_ = nullptr;  // SetPredictor
  SupportPairs support_;                  // the last force pass's pairs (with step bins: NeighbourBinBound)
  std::vector<PetscReal> uimp_, uimp_c_;  // UExchange (lp_ slots, then owned), and the active set's
  ReachMask reach_;                       // which particles of lp_ the active set needs
  std::vector<char> act_keep_;
  // A compact pass that fills whole rows of lp_ only for the particles some active set reads
  // (row_need_, owned; after the halo's sum of flags): xh_ holds every particle's position, h
  // guess and m (kXh values) for the halo, the reach mask and the h check.
  static constexpr PetscInt kXh = 5;
  bool rows_some_ = false;
  std::vector<PetscReal> xh_;
  std::vector<PetscInt> row_need_;
  std::vector<PetscInt> act_ghosts_;      // the active set's ghosts (Halo::Select)
  bool last_compact_ = false;  // the last evaluation ran on lc_ (its list indexes lc_)
  std::vector<PetscReal> bin_k_;   // NeighbourBinBound's bins of owned + ghosts
  std::vector<PetscInt> bin_need_; // and their bounds
  std::vector<PetscInt> bin_kc_, bin_needc_;  // their k - gap and bounds, in its order
  std::vector<float> x_halo_;            // owned positions when the halo was built (single precision: a drift test only)
  // The reach of each owned particle in the halo (Halo::Build): a pair stays covered while the
  // reaches exceed the supports by the displacements since (HaloSlack, HaloValid); uniform: every
  // reach is the width of the largest h. Above halo_rwide_: a wide particle's own reach.
  std::vector<PetscReal> halo_reach_;
  bool halo_uniform_ = true;
  PetscReal halo_rwide_ = PETSC_MAX_REAL;
  PetscReal halo_rsk_ = 0;  // R (1 + skin): a support per unit h (HaloSlack)
  std::vector<PetscReal> divv_last_, cs_last_, h_last_;
  std::vector<PetscReal> hretry_;  // PrepareLocal: the h of an attempt's density pass, the next attempt's guess
  std::vector<PetscReal> divB_last_;
  PetscBool divB_valid_ = PETSC_FALSE;
  PetscReal dt_hint_ = 0, halo_steps_ = 1;
  PetscReal dt_stage_min_ = PETSC_MAX_REAL;
  PetscReal dt_eta_min_ = PETSC_MAX_REAL;  // smallest explicit diffusive limit seen (for the summary)
  PetscReal t_rhs_ = 0;                    // time of the evaluation in progress (for the external rates)
  PetscInt64 nrhs_ = 0, nlist_builds_ = 0, nhalo_builds_ = 0, nh_iter_ = 0, nh_solve_ = 0, npairs_ = 0;
  ExternalForce ext_force_ = nullptr;
  void *ext_ctx_ = nullptr;
  EtaFunction eta_fn_ = nullptr;
  void *eta_ctx_ = nullptr;
};

}  // namespace spmhd
