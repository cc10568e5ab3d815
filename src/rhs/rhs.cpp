#include "rhs/rhs.hpp"

#include <petsc/private/petscimpl.h>  // PetscObjectStateGet: the state counter PETSc keeps for caching

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "core/events.hpp"
#include "core/guards.hpp"
#include "core/tight.hpp"
#include "kinematic/kinematic.hpp"
#include "mhd/mhd.hpp"
#include "mhd/potentials.hpp"
#include "particles/check.hpp"
#include "sph/density.hpp"
#include "sph/eos.hpp"
#include "sph/force.hpp"
#include "sph/switches.hpp"

namespace spmhd {

// Halo for the kernel support of each particle's h (with the list skin) plus the distance two
// particles can close during the coming steps (BuildHaloFrom).
PetscErrorCode Rhs::BuildHalo() {
  PetscFunctionBegin;
  SwarmField<PetscReal> s, aux;
  PetscCall(s.Get(store_.swarm, fields::kState));
  PetscCall(aux.Get(store_.swarm, fields::kAux));
  PetscCall(BuildHaloFrom(s.data(), aux.data()));
  PetscCall(aux.Restore());
  PetscCall(s.Restore());
  PetscFunctionReturn(0);
}

PetscErrorCode Rhs::BuildHaloFrom(const PetscReal *s, const PetscReal *aux, const PetscReal *hcov, PetscInt hstride, const PetscReal *rates) {
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  PetscReal hmax = 0, vmax = 0, xabs = 0;
  const PetscInt nvar = lay_.nvar, iv = lay_.iv;
  std::vector<PetscReal> &hc = halo_reach_;  // first the h each particle's reach covers, then the reach
  ResizeTight(hc, n);
  for (PetscInt p = 0; p < n; ++p) {
    hc[p] = std::max(aux[p * lay_.naux + aH], hcov ? hcov[p * hstride] : 0.0);
    hmax = std::max(hmax, hc[p]);
    PetscReal v[3];  // the velocity of the evaluation (SetPredictor's, given the rates before it)
    for (int d = 0; d < 3; ++d)
      v[d] = pred_yh_ && rates ? pred_yh_[p * nvar + iv + d] + pred_w_[p] * rates[p * nvar + iv + d] : s[p * nvar + iv + d];
    vmax = std::max(vmax, std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    for (int d = 0; d < 3; ++d) xabs = std::max(xabs, std::fabs(s[p * lay_.nvar + lay_.ix + d]));
  }
  PetscReal hmed = 0;  // this rank's median h (the largest of the ranks' sets the wide threshold)
  if (n) {
    std::vector<PetscReal> hs(hc.begin(), hc.end());
    std::nth_element(hs.begin(), hs.begin() + n / 2, hs.end());
    hmed = hs[n / 2];
  }
  PetscReal loc[5] = {hmax, vmax, Excursion(s, n), xabs, hmed}, glob[5];
  PetscCallMPI(MPI_Allreduce(loc, glob, 5, MPIU_REAL, MPI_MAX, comm_));
  const PetscReal R = kernels::Radius(par_.kernel);
  // Particles that strayed out of their rank's block (migration waits for -migrate_margin) need
  // their neighbours that much farther out.
  const PetscReal exc = glob[2];
  // The reach of a particle of smoothing length h: the support with the list skin and 10% growth,
  // the displacement over the steps the halo is to serve (HaloValid), and the excursion (and
  // twice the rounding bound of the single-precision positions HaloValid compares with).
  auto reach = [&](PetscReal h) {
    return R * (1 + par_.skin) * h * 1.1 + 2.5 * halo_steps_ * glob[1] * dt_hint_ + exc + 4 * glob[3] * FLT_EPSILON;
  };
  // Every particle reaches at least as far as one of 1.25 times the median h; those beyond
  // (hot, rarefied gas: a blast's interior) are the halo's wide particles, with their own reach.
  // Where no h exceeds that, the halo is uniform: the width of the largest h.
  const PetscReal hthr = std::min(1.25 * glob[4], glob[0]), rthr = reach(hthr);
  halo_uniform_ = hthr >= glob[0];
  halo_rwide_ = rthr;
  halo_rsk_ = R * (1 + par_.skin);
  for (PetscInt p = 0; p < n; ++p) hc[p] = halo_uniform_ ? rthr : std::max(reach(hc[p]), rthr);
  if (halo_uniform_) PetscCall(halo_.Build(store_, n, s, lay_.nvar, rthr));
  else PetscCall(halo_.Build(store_, n, s, lay_.nvar, hc.data(), rthr));
  PetscCall(PetscInfo(nullptr, "halo: %" PetscInt_FMT " ghosts for %" PetscInt_FMT " owned particles, width %g (largest h %g; %" PetscInt_FMT " wide particles, h above %g)\n",
                      halo_.NumGhosts(), n, (double)halo_.Width(), (double)glob[0], halo_.NumWide(), (double)hthr));
  ++nhalo_builds_;
  nl_valid_ = PETSC_FALSE;  // ghost slots changed: the next pass builds a fresh neighbour list
  prep_id_ = -1;
  ResizeTight(x_halo_, 3 * n);
  for (PetscInt p = 0; p < n; ++p)
    for (int d = 0; d < 3; ++d) x_halo_[3 * p + d] = (float)s[p * lay_.nvar + d];
  PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// Largest distance of an owned particle (state s, n particles) outside this rank's block.
PetscReal Rhs::Excursion(const PetscReal *s, PetscInt n) const {
  PetscReal lo[3], hi[3], e2max = 0;
  store_.RankBox(store_.Rank(), lo, hi);
  for (PetscInt p = 0; p < n; ++p) e2max = std::max(e2max, BoxDistance2(s + p * lay_.nvar + lay_.ix, lo, hi, (int)par_.dim));
  return std::sqrt(e2max);
}

// Whether the halo still covers every pair. A pair (i, j), i owned here, j elsewhere, within the
// support R (1 + skin) max(h_i, h_j): its j is a ghost here by j's reach to this block, since
// j's distance to the block at the build is at most the support + d_j (j's displacement since) + e
// (the distance of i outside the block now), and by the reach of i where i is wide, since j was
// within the support + d_i + d_j of it. So the halo holds while d + e <= the smallest slack
// (HaloSlack; a uniform halo: its width less the largest support) and d_w + d <= slack_w for each
// wide particle w (d: the largest displacement). hmax_local, slack_local, wide_local (the smallest
// slack_w - d_w), disp and exc: this rank's.
PetscErrorCode Rhs::HaloValid(PetscReal hmax_local, PetscReal slack_local, PetscReal wide_local, PetscReal disp, PetscReal exc,
                              PetscBool *valid, PetscBool *nonfinite) {
  PetscFunctionBegin;
  // The third entry: some owned state holds a non-finite value (*nonfinite on entry, this rank);
  // the fourth and fifth: minus the smallest slack and minus the smallest slack_w - d_w.
  PetscReal loc[6] = {disp, hmax_local, nonfinite && *nonfinite ? 1.0 : 0.0, -slack_local, -wide_local, exc}, glob[6];
  PetscCallMPI(MPI_Allreduce(loc, glob, 6, MPIU_REAL, MPI_MAX, comm_));
  if (nonfinite) *nonfinite = glob[2] > 0 ? PETSC_TRUE : PETSC_FALSE;
  if (halo_uniform_) {
    const PetscReal need = halo_rsk_ * glob[1] + glob[0] + glob[5];
    *valid = need <= halo_.Width() ? PETSC_TRUE : PETSC_FALSE;
  } else *valid = glob[0] + glob[5] <= -glob[3] && glob[0] <= -glob[4] ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

// Neighbour list of L (lp_, or the active set lc_) at its current h; later passes reuse lp_'s list
// while the particles stay in its reach.
PetscErrorCode Rhs::BuildNeighbours(const LocalParticles &L) {
  PetscFunctionBegin;
  const PetscReal box[3] = {m_.grid_hi[0] - m_.grid_lo[0], m_.grid_hi[1] - m_.grid_lo[1], m_.grid_hi[2] - m_.grid_lo[2]};
  const PetscReal pairs = kernels::LatticeNeighbours(par_.kernel, par_.hfact, par_.skin, (int)par_.dim);
  PetscCall(nl_.Build((int)par_.dim, L.nown, L.nloc, L.S.data(), L.nvar, L.q.data() + qH, kNq, kernels::Radius(par_.kernel) * (1 + par_.skin),
                      grid_lo_.data(), box, pairs));
  nl_valid_ = &L == &lp_ ? PETSC_TRUE : PETSC_FALSE;
  ++nlist_builds_;
  PetscFunctionReturn(0);
}

// The active set of an evaluation with individual time steps: lc_ holds the active owned
// particles first (its "owned" ones), then the other particles of lp_ that can pair with one of
// them (inactive owned ones and ghosts, which only act on the active; ReachMask at the h of lp_
// and the list's reach), in lp_'s order, so that the passes run unchanged on it.
// perm_[c] is the lp_ slot of lc_ slot c. The ghosts hold their positions, m and h; the halo
// then takes only the set's ghosts (Halo::Select), which get the rest of their state and bins here
// and their density results after the EOS.
PetscErrorCode Rhs::GatherActive(const std::vector<char> &active, const RowSource &src) {
  PetscFunctionBegin;
  const PetscInt nown = lp_.nown, nloc = lp_.nloc, nvar = lp_.nvar;
  // positions and h of every particle: lp_'s rows, or xh_ (rows_some_)
  const PetscReal *x = rows_some_ ? xh_.data() : lp_.S.data() + lay_.ix, *h = rows_some_ ? xh_.data() + 3 : lp_.q.data() + qH;
  const PetscInt xs = rows_some_ ? kXh : nvar, hs = rows_some_ ? kXh : kNq;
  PetscReal hall = 0;  // the largest h of all
  for (PetscInt p = 0; p < nloc; ++p) hall = std::max(hall, h[p * hs]);
  perm_.clear();
  for (PetscInt p = 0; p < nown; ++p)
    if (active[p]) perm_.push_back(p);
  lc_.nown = (PetscInt)perm_.size();
  ResizeTight(act_keep_, nloc);
  reach_.Mark((int)par_.dim, nloc, x, xs, h, hs, perm_.data(), lc_.nown, hall, kernels::Radius(par_.kernel) * (1 + par_.skin),
              act_keep_.data());
  for (PetscInt p = 0; p < nloc; ++p)
    if (act_keep_[p] && (p >= nown || !active[p])) perm_.push_back(p);
  lc_.nloc = (PetscInt)perm_.size();
  lc_.nvar = nvar;
  std::vector<PetscInt> &g = act_ghosts_;
  g.clear();
  for (PetscInt c = lc_.nown; c < lc_.nloc; ++c)
    if (perm_[c] >= nown) g.push_back(perm_[c] - nown);
  PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
  PetscCall(halo_.Select(g));
  if (rows_some_) {
    // The owned rows that some active set reads: this one's, and those of the ghosts that the
    // others' sets hold (their flags summed into the owners); then those rows in full, and the
    // set's ghosts' m and h (the rest of their rows from their owners below and after the EOS).
    AssignTight(row_need_, nloc, (PetscInt)0);
    for (PetscInt c = 0; c < lc_.nloc; ++c) row_need_[perm_[c]] = 1;
    PetscCall(halo_.ReduceMax(row_need_.data()));
    for (PetscInt p = 0; p < nown; ++p)
      if (row_need_[p])
        FillOwnedRow(p, src, xh_[(size_t)kXh * p + 3], active[p] != 0);
    for (PetscInt c = lc_.nown; c < lc_.nloc; ++c) {
      const PetscInt p = perm_[c];
      if (p < nown) continue;
      PetscReal *qp = &lp_.q[p * kNq];
      std::fill_n(qp, kNq, 0.0);
      qp[qM] = xh_[(size_t)kXh * p + 4], qp[qH] = xh_[(size_t)kXh * p + 3];
    }
  }
  PetscCall(halo_.Bcast(nvar, lp_.S.data(), lay_.ix));
  if (!lp_.kb.empty()) PetscCall(halo_.Bcast(2, lp_.kb.data(), -1));
  PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  ResizeTight(lc_.S, lc_.nloc * nvar);
  for (PetscInt c = 0; c < lc_.nloc; ++c) {
    const PetscReal *srow = &lp_.S[perm_[c] * nvar];
    PetscReal *dst = &lc_.S[c * nvar];
    for (PetscInt k = 0; k < nvar; ++k) dst[k] = srow[k];
  }
  ResizeTight(lc_.q, lc_.nloc * kNq);
  CopyActive(false);
  lc_.kb.clear();
  if (!lp_.kb.empty()) {
    ResizeTight(lc_.kb, 2 * (size_t)lc_.nloc);
    for (PetscInt c = 0; c < lc_.nloc; ++c) lc_.kb[2 * c] = lp_.kb[2 * perm_[c]], lc_.kb[2 * c + 1] = lp_.kb[2 * perm_[c] + 1];
  }
  PetscFunctionReturn(0);
}

// The h guess of an evaluation: the last h carried to time t by d ln h/dt = div v/dim (Price 2012,
// eq. 30 with drho/dt = -rho div v), to second order with the change of d ln h/dt since the
// evaluation before, so Newton starts O(dt^3) from the root (1.40 Newton iterations per particle
// and pass on orszag_tang.opts -nx 64 against 1.81 to first order).
// (The second-order term only forward in time, from an evaluation at least dt1/2 before, and
// at most as large as the first-order one: RK stages' rates change abruptly.) An inactive
// particle: to first order (InactiveGrowth), as the h it shows its neighbours.
inline PetscReal Rhs::HGuess(const PetscReal *a, bool act) const {
  if (!act) return a[aH] * (1 + InactiveGrowth(a));
  const PetscReal dt1 = t_rhs_ - a[aTh], dtp = a[aTh] - a[aThPrev], x1 = dt1 * a[aDlnhDt];
  const PetscReal x2 = dt1 > 0 && dtp >= 0.5 * dt1 ? 0.5 * (a[aDlnhDt] - a[aDlnhDtPrev]) / dtp * dt1 * dt1 : 0.0;
  return a[aH] * (1 + std::clamp(x1 + std::clamp(x2, -std::fabs(x1), std::fabs(x1)), -0.2, 0.2));
}

// The relative change of h of an inactive particle since its last evaluation, (t - t_h) d ln h/dt.
inline PetscReal Rhs::InactiveGrowth(const PetscReal *a) const { return std::clamp((t_rhs_ - a[aTh]) * a[aDlnhDt], -0.2, 0.2); }

// Owned particle p's rows of lp_: its state (the predictor's where one is set) and q: m, h, flag
// and, inactive, the density of its last evaluation carried to t, rho = rho_last (h_last/h)^dim,
// Omega and alpha_B as they were.
void Rhs::FillOwnedRow(PetscInt p, const RowSource &src, PetscReal h, bool act) {
  const PetscInt nvar = lay_.nvar;
  const PetscReal *up = src.u + p * nvar, *a = src.aux + p * lay_.naux;
  PetscReal *Sp = &lp_.S[p * nvar];
  std::copy_n(up, nvar, Sp);
  if (pred_yh_) Predict(lay_, pred_yh_ + p * nvar, pred_w_[p], src.rates + p * nvar, Sp);  // BlockLeapfrog's closing-kick predictor
  PetscReal *qp = &lp_.q[p * kNq];
  std::fill_n(qp, kNq, 0.0);
  qp[qM] = src.mass[p];
  qp[qH] = h;
  qp[qFlag] = src.flag[p];
  if (act) return;
  qp[qRho] = a[aRho] / IntPow(1 + InactiveGrowth(a), (int)par_.dim);
  qp[qOmega] = a[aOmega];
  qp[qAlphaB] = a[aAlphaB];
  if (lay_.naux == kNauxPot) std::copy_n(a + aBlast, 3, &lp_.B[3 * p]);  // a potential formulation's B
}

// q (and with fields: B and psi too) between lp_ and lc_: to_lp copies the active set's owned
// slots into lp_; otherwise every lc_ slot is taken from lp_.
void Rhs::CopyActive(bool to_lp, bool fields) {
  auto copy = [&](std::vector<PetscReal> &full, std::vector<PetscReal> &comp, auto kc) {
    constexpr PetscInt k = decltype(kc)::value;  // a row width known here: no library call per row
    if (full.empty()) return;
    ResizeTight(comp, lc_.nloc * k);
    if (to_lp) {
      for (PetscInt c = 0; c < lc_.nown; ++c) std::copy_n(&comp[c * k], k, &full[perm_[c] * k]);
    } else {
      for (PetscInt c = 0; c < lc_.nloc; ++c) std::copy_n(&full[perm_[c] * k], k, &comp[c * k]);
    }
  };
  copy(lp_.q, lc_.q, std::integral_constant<PetscInt, kNq>());
  if (!fields) return;
  lc_.iBS = lp_.iBS;
  if (lp_.iBS < 0) copy(lp_.B, lc_.B, std::integral_constant<PetscInt, 3>());
  copy(lp_.psi, lc_.psi, std::integral_constant<PetscInt, 1>());
  lc_.ch = lp_.ch;
  lc_.sigma_clean = lp_.sigma_clean;
}

// The ghosts' q from their owners; with an active set, its owned slots go to lp_ first and the
// set is gathered again (the grown h may reach particles it left out).
PetscErrorCode Rhs::SyncGhostQ(const std::vector<char> *active, const RowSource &src) {
  PetscFunctionBegin;
  if (active) CopyActive(true);
  PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
  PetscCall(halo_.SelectAll());  // every ghost's grown h: some may now reach the active set
  if (rows_some_) {
    for (PetscInt c = 0; c < lc_.nown; ++c) xh_[(size_t)kXh * perm_[c] + 3] = lc_.Q(c, qH);
    PetscCall(halo_.Bcast(kXh, xh_.data(), 0));
  } else PetscCall(halo_.Bcast(kNq, lp_.q.data(), -1));
  PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  if (active) PetscCall(GatherActive(*active, src));
  PetscFunctionReturn(0);
}

// The h iteration diverges when the kernel support at the largest h reaches past the DMDA box (no
// density there is resolved), or when the passes (or halo rebuilds) keep outgrowing their reach.
PetscErrorCode Rhs::HDiverges(int pass, PetscInt64 outgrown) {
  PetscFunctionBegin;
  PetscReal hmax = 0;  // a non-finite h counts as beyond the box
  for (PetscInt p = 0; p < lp_.nown; ++p) {
    const PetscReal h = rows_some_ ? xh_[(size_t)kXh * p + 3] : lp_.Q(p, qH);
    hmax = std::max(hmax, std::isfinite(h) ? h : PETSC_MAX_REAL);
  }
  PetscReal glob[1];
  PetscCallMPI(MPI_Allreduce(&hmax, glob, 1, MPIU_REAL, MPI_MAX, comm_));
  PetscReal box = 0;
  for (int d = 0; d < par_.dim; ++d) box = std::max(box, m_.grid_hi[d] - m_.grid_lo[d]);
  const PetscReal R = kernels::Radius(par_.kernel);
  // outgrown < 0: the caller counts halo rebuilds, not neighbour searches.
  const std::string what = outgrown < 0 ? "halo rebuilds for the growing h"
                                        : "neighbour searches: " + std::to_string(outgrown) + " particles outgrow them";
  PetscCheck(R * glob[0] <= box, comm_, PETSC_ERR_CONV_FAILED, "h iteration diverges at t = %g: h = %g, kernel support %g beyond the box (%g) after %d %s",
             (double)t_rhs_, (double)glob[0], (double)(R * glob[0]), (double)box, pass, what.c_str());
  PetscCheck(pass < 100, comm_, PETSC_ERR_CONV_FAILED, "h iteration did not settle at t = %g after %d %s", (double)t_rhs_, pass, what.c_str());
  PetscFunctionReturn(0);
}

// Fills lp_ (owned + ghosts), runs the density pass and, unless for_output, the force pass.
// active (individual time steps): only the marked owned particles get new h, density and rates;
// the others act on them with their predicted state and the density of their last evaluation.
PetscErrorCode Rhs::PrepareLocal(const PetscReal *u, PetscBool for_output, PetscReal *rates, const std::vector<char> *active) {
  PetscFunctionBegin;
  prep_id_ = -1;  // lp_ no longer belongs to the Vec PrepareAt saw last
  divB_valid_ = PETSC_FALSE;
  const PetscInt nvar = lay_.nvar;
  PetscInt nown;
  PetscCall(store_.LocalSize(&nown));
  // The passes run on the active set lc_ when some particle of some rank is inactive.
  bool compact = false;
  if (active) {
    PetscInt64 cnt[2] = {0, nown};
    for (PetscInt p = 0; p < nown; ++p) cnt[0] += (*active)[p] ? 1 : 0;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, cnt, 2, MPIU_INT64, MPI_SUM, comm_));
    compact = cnt[0] < cnt[1];
    PetscCheck(!compact || !ext_force_, comm_, PETSC_ERR_SUP, "individual time steps do not take the rates of a coupling code (SpmhdSetExternalForce)");
  }
  // An output pass at the positions of the last evaluation, when that was a full pass on the
  // current list (the leapfrog's end-of-step evaluation, before migration): its density results
  // stand (rho, h, Omega and the list depend on the positions alone), and only the state, which
  // the closing kick changed, is taken again with what follows from it (EOS, B, the ghosts' rows).
  int keep = for_output && !active && !last_compact_ && nl_valid_ && lp_.nloc == nown + halo_.NumGhosts() && SawPositions(u, nown);
  if (for_output) PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &keep, 1, MPI_INT, MPI_LAND, comm_));  // (every rank's call is for output or none's)
  last_compact_ = compact;
  // Individual time steps with conduction: its exchange (ForcePass, uimp). The limiter's pairs
  // are those of this pass, if it has a force pass with step bins.
  const bool cross = active && kb_owned_ && !for_output && par_.eos == Eos::Adiabatic && par_.ac_alpha > 0;
  uimp_.clear();
  support_.begin.clear();
  auto is_active = [&](PetscInt p) { return !compact || (*active)[p]; };
  // A compact pass takes the whole rows of the particles around the active set only, unless a
  // quantity of the pass is taken over every particle: MHD's cleaning speed (the largest fast
  // speed of all), the kinematic flows' velocities.
  rows_some_ = compact && !par_.mhd.on && par_.kin.flow == KinematicFlow::None;
  SwarmField<PetscReal> auxf, massf;
  SwarmField<PetscInt> flagf;
  PetscCall(auxf.Get(store_.swarm, fields::kAux));
  PetscCall(massf.Get(store_.swarm, fields::kMass));
  PetscCall(flagf.Get(store_.swarm, fields::kFlag));
  PetscReal *aux = auxf.data(), *mass = massf.data();
  const PetscInt *flag = flagf.data();
  const PetscReal R = kernels::Radius(par_.kernel);
  DensityResult dres;
  bool reused = false;
  PetscCheck(!pred_yh_ || rates, comm_, PETSC_ERR_ARG_NULL, "a predicted evaluation needs the rates before it");
  const RowSource src = {u, aux, mass, flag, rates};
  if (keep) {
    for (PetscInt p = 0; p < nown; ++p) std::copy_n(u + p * nvar, nvar, &lp_.S[p * nvar]);
    if (par_.kin.flow != KinematicFlow::None) KinematicSetVelocities(par_.kin, lay_, nown, lp_.S.data());
    PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
    PetscCall(halo_.SelectAll());
    PetscCall(halo_.Bcast(nvar, lp_.S.data(), lay_.ix));
    PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  }
  // A new halo for the h each owned particle shows (its guess: xh_ with rows_some_, else its row of lp_).
  bool retry_h = false;  // the attempt takes the h of the last one's density pass (hretry_)
  auto rebuild_halo = [&]() { return rows_some_ ? BuildHaloFrom(u, aux, xh_.data() + 3, kXh, rates) : BuildHaloFrom(u, aux, lp_.q.data() + qH, kNq, rates); };
  for (int attempt = 0; !keep; ++attempt) {
    if (attempt > 0) PetscCall(HDiverges(attempt, -1));  // -1: counting halo rebuilds
    lp_.nown = nown;
    lp_.nvar = nvar;
    lp_.nloc = nown + halo_.NumGhosts();
    ResizeDiscard(lp_.S, lp_.nloc * nvar);
    ResizeDiscard(lp_.q, lp_.nloc * kNq);  // the ghosts' rows come from their owners below (m and h first, whole after the EOS)
    if (compact && lay_.naux == kNauxPot) {  // B of the inactive particles from aux (FillOwnedRow), the active set's from its field pass
      ResizeTight(lp_.B, 3 * (size_t)lp_.nloc);
      AssignTight(lp_.psi, lp_.nloc, 0.0);
    }
    // One pass over the owned particles: the h guess, what the halo check needs (largest h,
    // displacement since the halo was built, a non-finite state), and the rows of lp_ (state, q:
    // m, h, flag and what an inactive particle shows its neighbours); with rows_some_, only the
    // position, h and m of each (xh_), and the rows of the particles that the active set reads
    // come in GatherActive.
    PetscReal hmax = 0, hmax_inactive = 0, disp2 = 0, xabs = 0, exc2 = 0;
    PetscReal slack = PETSC_MAX_REAL, slack_inactive = PETSC_MAX_REAL;  // (HaloSlack: a halo with wide particles)
    PetscReal wide = PETSC_MAX_REAL, wide_inactive = PETSC_MAX_REAL;    // (slack_w - d_w: HaloValid)
    const bool slacks = !halo_uniform_;
    PetscReal blo[3] = {0, 0, 0}, bhi[3] = {0, 0, 0};
    store_.RankBox(store_.Rank(), blo, bhi);
    PetscBool valid, nonfinite = PETSC_FALSE;
    if (rows_some_) ResizeTight(xh_, (size_t)kXh * lp_.nloc);
    for (PetscInt p = 0; p < nown; ++p) {
      const PetscReal *a = &aux[p * lay_.naux], *up = u + p * nvar;
      bool fin = true;
      for (PetscInt k = 0; k < nvar; ++k) fin = fin && std::isfinite(up[k]);
      if (!fin) nonfinite = PETSC_TRUE;
      const bool act = is_active(p);
      const PetscReal h = retry_h && act ? hretry_[p] : for_output ? a[aH] : HGuess(a, act);
      if (!act) hmax_inactive = std::max(hmax_inactive, h);
      PetscReal sl = PETSC_MAX_REAL;
      if (slacks) {
        sl = HaloSlack(p, h);
        slack = std::min(slack, sl);
        if (!act) slack_inactive = std::min(slack_inactive, sl);
      }
      if (rows_some_) {
        PetscReal *xp = &xh_[(size_t)kXh * p];
        xp[0] = up[lay_.ix], xp[1] = up[lay_.ix + 1], xp[2] = up[lay_.ix + 2], xp[3] = h, xp[4] = mass[p];
      } else FillOwnedRow(p, src, h, act);
      hmax = std::max(hmax, h);
      PetscReal d2 = 0;
      for (int d = 0; d < 3; ++d) {
        const PetscReal e = up[lay_.ix + d] - (PetscReal)x_halo_[3 * p + d];
        d2 += e * e;
        xabs = std::max(xabs, std::fabs(up[lay_.ix + d]));
      }
      disp2 = std::max(disp2, d2);
      exc2 = std::max(exc2, BoxDistance2(up + lay_.ix, blo, bhi, (int)par_.dim));
      if (slacks && WideInHalo(p)) {
        const PetscReal wsl = sl - std::sqrt(d2);
        wide = std::min(wide, wsl);
        if (!act) wide_inactive = std::min(wide_inactive, wsl);
      }
    }
    if (par_.kin.flow != KinematicFlow::None) KinematicSetVelocities(par_.kin, lay_, nown, lp_.S.data());
    // x_halo_ holds the positions to a relative 2^-24: the displacement is known to sqrt(3) |x| 2^-24
    const PetscReal round = 2 * xabs * FLT_EPSILON, disp = std::sqrt(disp2) + round, exc = std::sqrt(exc2);
    // a wide particle's displacement since the build (with the rounding bound)
    auto disp_of = [&](PetscInt p) {
      PetscReal d2 = 0;
      for (int d = 0; d < 3; ++d) {
        const PetscReal e = u[p * nvar + lay_.ix + d] - (PetscReal)x_halo_[3 * p + d];
        d2 += e * e;
      }
      return std::sqrt(d2) + round;
    };
    wide -= round, wide_inactive -= round;
    PetscCall(HaloValid(hmax, slack, wide, disp, exc, &valid, attempt == 0 ? &nonfinite : nullptr));
    if (nonfinite) {
      // No neighbour search or density pass can take a non-finite state: the rates carry the
      // non-finite values on (the state guard stops the run after the step, naming the particle),
      // and a pass without rates (output, implicit solves) stops here.
      PetscCall(NonFiniteState(u, for_output, rates));
      PetscFunctionReturn(0);
    }
    if (!valid) {
      // Wide enough for the guesses, which may exceed the last h (built from aux alone, the halo
      // would come out the same and the guesses would never fit).
      PetscCall(rebuild_halo());
      continue;
    }
    PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
    PetscCall(halo_.SelectAll());
    // Every ghost's state (with an active set: its position only, the rest for the set's ghosts in
    // GatherActive). The search and the density pass read the ghosts' m and h only; their whole
    // rows come after the EOS.
    if (rows_some_) PetscCall(halo_.Bcast(kXh, xh_.data(), 0));
    else {
      if (compact) PetscCall(halo_.BcastColumns(nvar, lay_.ix, 3, lp_.S.data(), 0));
      else PetscCall(halo_.Bcast(nvar, lp_.S.data(), lay_.ix));
      static_assert(qM == 0 && qH == 1, "m and h lead the rows of q");
      PetscCall(halo_.BcastColumns(kNq, qM, 2, lp_.q.data()));
    }
    if (cross) {  // the bins of every particle of the pass
      ResizeTight(lp_.kb, 2 * (size_t)lp_.nloc);
      std::copy_n(kb_owned_, 2 * nown, lp_.kb.begin());
      if (!compact) PetscCall(halo_.Bcast(2, lp_.kb.data(), -1));
    } else lp_.kb.clear();
    PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
    if (compact) {
      PetscCall(PetscLogEventBegin(ev.active_set, 0, 0, 0, 0));
      PetscCall(GatherActive(*active, src));
      PetscCall(PetscLogEventEnd(ev.active_set, 0, 0, 0, 0));
    }
    LocalParticles &L = compact ? lc_ : lp_;
    // Neighbour list and density; rebuild the list while some h outgrows it.
    PetscInt64 outgrown = 0;
    // A particle whose h outgrows its list is searched again at its larger reach, as often as it
    // takes (HDiverges stops a run whose h grows past the box).
    for (int pass = 0;; ++pass) {
      PetscCall(PetscLogStagePush(ev.stage_neighbours));
      PetscCall(PetscLogEventBegin(ev.neighbours, 0, 0, 0, 0));
      // A list serves the later passes (stages, steps, output) while the particles stay in its reach.
      reused = !compact && pass == 0 && nl_valid_ && nl_.Track(lp_.nloc, lp_.S.data(), nvar, R);
      if (!reused) PetscCall(BuildNeighbours(L));
      PetscCall(PetscLogEventEnd(ev.neighbours, 0, 0, 0, 0));
      PetscCall(PetscLogStagePop());
      PetscCall(PetscLogStagePush(ev.stage_density));
      PetscCall(PetscLogEventBegin(ev.density, 0, 0, 0, 0));
      PetscCall(DensityPass(par_, lay_, nl_, par_.skin, L, &dres));
      nh_iter_ += dres.n_sums;
      nh_solve_ += L.nown;
      PetscCall(PetscLogEventEnd(ev.density, 0, 0, 0, 0));
      PetscCall(PetscLogStagePop());
      PetscInt64 loc = dres.n_outgrown;
      PetscCallMPI(MPI_Allreduce(&loc, &outgrown, 1, MPIU_INT64, MPI_SUM, comm_));
      if (!outgrown) break;
      PetscCall(HDiverges(pass, outgrown));
      PetscCall(SyncGhostQ(compact ? active : nullptr, src));  // ghosts learn the grown h guesses
    }
    if (compact) {
      CopyActive(true);
      ResizeTight(lp_.curlv, nown);
      for (PetscInt c = 0; c < lc_.nown; ++c) lp_.curlv[perm_[c]] = lc_.curlv[c];
    }
    if (compact) {  // only the active particles' h changed
      hmax = hmax_inactive;
      slack = slack_inactive;
      wide = wide_inactive;
      for (PetscInt c = 0; c < lc_.nown; ++c) {
        const PetscInt p = perm_[c];
        hmax = std::max(hmax, lc_.Q(c, qH));
        if (!slacks) continue;
        const PetscReal sl = HaloSlack(p, lc_.Q(c, qH));
        slack = std::min(slack, sl);
        if (WideInHalo(p)) wide = std::min(wide, sl - disp_of(p));
      }
    } else {
      hmax = 0;
      slack = PETSC_MAX_REAL;
      wide = PETSC_MAX_REAL;
      for (PetscInt p = 0; p < nown; ++p) {
        hmax = std::max(hmax, lp_.Q(p, qH));
        if (!slacks) continue;
        const PetscReal sl = HaloSlack(p, lp_.Q(p, qH));
        slack = std::min(slack, sl);
        if (WideInHalo(p)) wide = std::min(wide, sl - disp_of(p));
      }
    }
    PetscCall(HaloValid(hmax, slack, wide, disp, exc, &valid, nullptr));
    if (valid) break;
    // The evaluated particles' h is at t now and serves as the next attempt's guess (hretry_; aux
    // keeps the history of the h guess, so that a retry, which depends on the ranks' blocks, leaves
    // no trace in the next evaluation's guess); an inactive particle keeps its guess, and the halo
    // covers the h each shows.
    ResizeTight(hretry_, nown);
    for (PetscInt p = 0; p < nown; ++p)
      if (is_active(p)) hretry_[p] = lp_.Q(p, qH);
    retry_h = true;
    if (rows_some_)
      for (PetscInt c = 0; c < lc_.nown; ++c) xh_[(size_t)kXh * perm_[c] + 3] = lc_.Q(c, qH);
    PetscCall(rebuild_halo());
  }
  // Equation of state and the viscosity parameter (every owned particle: an inactive one with the
  // density of its last evaluation and its predicted u), then the ghosts get the density results.
  // Without MHD the signal speed is the sound speed (MhdSignalSpeeds, here in the same pass).
  for (PetscInt p = 0; p < nown; ++p) {
    if (rows_some_ && !row_need_[p]) continue;
    const PetscReal uu = lay_.iu >= 0 ? lp_.S[p * nvar + lay_.iu] : 0;
    PetscReal *qp = &lp_.q[p * kNq];
    EosPressure(par_, qp[qRho], uu, &qp[qP], &qp[qCs]);
    qp[qAlpha] = ViscosityAlpha(par_, lay_, &lp_.S[p * nvar], &aux[p * lay_.naux]);
    if (!par_.mhd.on) qp[qVsig] = qp[qCs];
  }
  if (rs_.on) PetscCall(OhmicFillEta(par_, eta_fn_, eta_ctx_, lp_));
  if (par_.mhd.on) PetscCall(MagneticFieldLocal(compact));
  else {
    PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
    PetscCall(halo_.Bcast(kNq, lp_.q.data(), -1));
    PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  }
  if (reused) {
    // A reused list must also cover the ghosts' new h (the force pass uses max(h_i, h_j)).
    bool ok = true;
    for (PetscInt p = 0; p < lp_.nloc && ok; ++p) ok = lp_.Q(p, qH) <= nl_.Reach(p, par_.skin);
    if (!ok) {
      PetscCall(PetscLogEventBegin(ev.neighbours, 0, 0, 0, 0));
      PetscCall(BuildNeighbours(lp_));
      PetscCall(PetscLogEventEnd(ev.neighbours, 0, 0, 0, 0));
    }
  }
  if (!for_output) {
    LocalParticles &L = compact ? lc_ : lp_;
    const PetscInt nact = L.nown;
    auto slot = [&](PetscInt c) { return compact ? perm_[c] : c; };  // owned slot of L's particle c
    if (compact) CopyActive(false, true);  // the fields and the ghosts' results into the active set
    for (PetscInt c = 0; c < nact; ++c) {
      const PetscInt p = slot(c);
      PetscReal *a = &aux[p * lay_.naux];
      a[aH] = lp_.Q(p, qH);
      if (lay_.naux >= kNaux) {  // what an inactive particle shows its neighbours (individual steps)
        a[aRho] = lp_.Q(p, qRho);
        a[aOmega] = lp_.Q(p, qOmega);
        a[aAlphaB] = lp_.Q(p, qAlphaB);
        if (lay_.naux == kNauxPot) std::copy_n(&lp_.B[3 * p], 3, a + aBlast);
      }
      a[aDlnhDtPrev] = a[aDlnhDt];
      a[aThPrev] = a[aTh];
      a[aDlnhDt] = lp_.Q(p, qDivv) / par_.dim;
      a[aTh] = t_rhs_;
    }
    if (!compact && par_.av_switch == AvSwitch::CD10) {  // (individual steps refuse cd10)
      ResizeTight(divv_last_, nown);
      ResizeTight(cs_last_, nown);
      ResizeTight(h_last_, nown);
      for (PetscInt p = 0; p < nown; ++p) {
        divv_last_[p] = lp_.Q(p, qDivv);
        cs_last_[p] = lp_.Q(p, qCs);
        h_last_[p] = lp_.Q(p, qH);
      }
    }
    PetscCall(PetscLogStagePush(ev.stage_force));
    PetscCall(PetscLogEventBegin(ev.force, 0, 0, 0, 0));
    ForceResult fres;
    AssignTight(divB_last_, nact, 0.0);
    ResizeTight(dt_each_, nact);
    // the active set's rates, scattered to their particles below (the others keep theirs)
    if (compact) AssignTight(rates_c_, nact * nvar, 0.0);
    PetscReal *Lrates = compact ? rates_c_.data() : rates;
    std::vector<PetscReal> &uimpL = compact ? uimp_c_ : uimp_;
    if (cross) AssignTight(uimpL, L.nloc, 0.0);
    PetscCall(ForcePass(par_, lay_, nl_, L, Lrates, &fres, divB_last_.data(), dt_each_.data(), cross ? uimpL.data() : nullptr,
                        kb_owned_ ? &support_ : nullptr));
    if (cross) {  // into the lp_ slots, the ghosts' to their owners
      if (compact) {
        AssignTight(uimp_, lp_.nloc, 0.0);
        for (PetscInt c = 0; c < lc_.nloc; ++c) uimp_[perm_[c]] += uimp_c_[c];
      }
      PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
      PetscCall(halo_.ReduceSum(uimp_.data()));
      PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
      uimp_.resize(nown);
    }
    divB_valid_ = !compact && par_.mhd.on && par_.mhd.formulation == Formulation::B ? PETSC_TRUE : PETSC_FALSE;
    ViscosityRates(par_, lay_, L, Lrates);
    if (par_.mhd.on) PetscCall(MhdFormulation(par_).rates(par_, lay_, nl_, L, Lrates));
    if (rs_.rhs_diffuse || rs_.rhs_heat) {
      PetscReal dt_eta;
      PetscCall(OhmicRates(par_, lay_, nl_, L, rs_.rhs_diffuse, rs_.rhs_heat, Lrates, &dt_eta));
      dt_eta_min_ = std::min(dt_eta_min_, dt_eta);
      if (rs_.dt_limit) {
        dt_stage_min_ = std::min(dt_stage_min_, dt_eta);
        for (PetscInt c = 0; c < nact; ++c) {  // the explicit diffusive limit of each particle (OhmicRates' bound)
          const PetscReal eta = L.Q(c, qEta), h = L.Q(c, qH);
          if (eta > 0 && L.Q(c, qFlag) == 0) dt_each_[c] = std::min(dt_each_[c], par_.mhd.resist.cfl * h * h / eta);
        }
      }
    }
    if (ext_force_) {
      // Fixed boundary particles keep the motion the SPH rates give them.
      std::vector<PetscReal> fixed;
      for (PetscInt p = 0; p < nown; ++p)
        if (flag[p]) fixed.insert(fixed.end(), rates + p * nvar, rates + (p + 1) * nvar);
      PetscCall(ext_force_(ext_ctx_, t_rhs_, nown, lay_, u, mass, rates));
      const PetscReal *src = fixed.data();
      for (PetscInt p = 0; p < nown; ++p) {
        if (!flag[p]) continue;
        std::copy(src, src + nvar, rates + p * nvar);
        src += nvar;
      }
    }
    if (par_.kin.flow != KinematicFlow::None) KinematicRates(par_.kin, lay_, nown, rates);
    if (compact)
      for (PetscInt c = 0; c < nact; ++c) std::copy_n(&rates_c_[c * nvar], nvar, rates + perm_[c] * nvar);
    // kinematic mode applies no accelerations: no force criterion
    const bool kin = par_.kin.flow != KinematicFlow::None;
    if (lay_.naux >= kNaux)  // the bins' step limits (individual steps)
      for (PetscInt c = 0; c < nact; ++c) aux[slot(c) * lay_.naux + aDtLim] = dt_each_[c];
    PetscCall(PetscLogEventEnd(ev.force, 0, 0, 0, 0));
    PetscCall(PetscLogStagePop());
    const PetscReal dt_force = kin ? PETSC_MAX_REAL : fres.dt_force;
    npairs_ += fres.npairs;
    dt_stage_min_ = std::min(dt_stage_min_, std::min(fres.dt_courant, dt_force));
  }
  PetscCall(flagf.Restore());
  PetscCall(massf.Restore());
  PetscCall(auxf.Restore());
  PetscFunctionReturn(0);
}

// A state with a non-finite value reached an evaluation: the rates of each such particle are NaN
// and the others' zero (the step ends and the state guard names the particle); without rates, an
// error naming the particle.
PetscErrorCode Rhs::NonFiniteState(const PetscReal *u, PetscBool for_output, PetscReal *rates) {
  PetscFunctionBegin;
  const PetscInt nvar = lay_.nvar;
  PetscInt nown;
  PetscCall(store_.LocalSize(&nown));
  nl_valid_ = PETSC_FALSE;
  lp_.nown = lp_.nloc = 0;  // no pass holds: nothing may read the last one's quantities
  if (!for_output) {
    for (PetscInt p = 0; p < nown; ++p) {
      bool bad = false;
      for (PetscInt k = 0; k < nvar; ++k) bad = bad || !std::isfinite(u[p * nvar + k]);
      std::fill(rates + p * nvar, rates + (p + 1) * nvar, bad ? std::numeric_limits<PetscReal>::quiet_NaN() : 0.0);
    }
    PetscFunctionReturn(0);
  }
  SwarmField<PetscReal> aux, mass;
  SwarmField<PetscInt64> gid;
  PetscCall(aux.Get(store_.swarm, fields::kAux));
  PetscCall(mass.Get(store_.swarm, fields::kMass));
  PetscCall(gid.Get(store_.swarm, fields::kGid));
  BadParticle bad;
  FindBadParticle(lay_, nown, u, aux.data(), mass.data(), nullptr, 1, gid.data(), 0, &bad);
  PetscInt64 gmin = bad.gid;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &gmin, 1, MPIU_INT64, MPI_MIN, comm_));
  PetscCall(ShareBadParticle(comm_, gmin, &bad));
  SETERRQ(comm_, PETSC_ERR_FP, "state guard: %s reached a density pass at t = %g", bad.Describe().c_str(), (double)t_rhs_);
}

// After the density pass and the EOS: B on owned particles from -mhd_formulation (optionally
// kernel-averaged, -mhd_vp_smooth), the fast speeds, the ghosts' density results, the cleaning
// speed, and B and psi on the ghosts (direct B: from their state; potentials: by the halo).
// compact (an active set): a potential formulation's field pass runs over the active particles
// (lc_, with its list), the others keep the B of their last evaluation (FillOwnedRow).
PetscErrorCode Rhs::MagneticFieldLocal(bool compact) {
  PetscFunctionBegin;
  const FormulationOps &fo = MhdFormulation(par_);
  const bool direct = par_.mhd.formulation == Formulation::B;
  if (compact && !direct) {
    PetscCall(fo.field(par_, lay_, nl_, lc_));
    // An inactive neighbour has no fresh U of the corrected curl (LocalParticles::vpx): in this evaluation the heating of
    // the artificial resistivity takes Y of the difference curl (-mhd_vp_force variational, which needs them all, is
    // refused with individual steps).
    lc_.nvpx = lp_.nvpx = 0;
    for (PetscInt c = 0; c < lc_.nown; ++c) std::copy_n(&lc_.B[3 * c], 3, &lp_.B[3 * perm_[c]]);
  } else PetscCall(fo.field(par_, lay_, nl_, lp_));
  if (par_.mhd.vp_smooth) {
    // <B>_i = sum_j B_j (m_j/rho_j) W_ij / sum_j (m_j/rho_j) W_ij over B = curl A (talk notes, "smoothing of the field")
    PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
    PetscCall(halo_.Bcast(kNq, lp_.q.data(), -1));
    PetscCall(halo_.Bcast(3, lp_.B.data(), -1));
    PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
    std::vector<PetscReal> Bs(3 * lp_.nown);
    PetscCall(MhdSmoothB(par_, nl_, lp_, Bs.data()));
    std::copy(Bs.begin(), Bs.end(), lp_.B.begin());
  }
  MhdSignalSpeeds(par_, lp_);
  PetscCall(PetscLogEventBegin(ev.halo, 0, 0, 0, 0));
  PetscCall(halo_.BcastBegin(kNq, lp_.q.data()));  // the three exchanges overlap
  if (!direct) PetscCall(halo_.BcastBegin(3, lp_.B.data()));
  if (lp_.nvpx > 0) PetscCall(halo_.BcastBegin(lp_.nvpx, lp_.vpx.data()));
  PetscCall(halo_.BcastEnd(kNq, lp_.q.data()));
  if (!direct) PetscCall(halo_.BcastEnd(3, lp_.B.data()));
  if (lp_.nvpx > 0) PetscCall(halo_.BcastEnd(lp_.nvpx, lp_.vpx.data()));
  PetscCall(PetscLogEventEnd(ev.halo, 0, 0, 0, 0));
  PetscCall(MhdCleaningSpeed(comm_, par_, lp_));
  lp_.sigma_clean = MhdCleanSigma(par_);
  if (direct) MhdFillFields(par_, lay_, 0, lp_.nloc, lp_);  // b_over_rho needs the ghosts' rho
  PetscFunctionReturn(0);
}

PetscErrorCode Rhs::Compute(PetscReal t, Vec U, Vec F) {
  PetscFunctionBegin;
  PetscCall(ComputeActive(t, U, F, nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode Rhs::ComputeActive(PetscReal t, Vec U, Vec F, const std::vector<char> *active) {
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(ev.rhs, 0, 0, 0, 0));
  t_rhs_ = t;
  VecArrayRead u;
  VecArray f;
  PetscCall(u.Get(U));
  PetscCall(f.Get(F));
  PetscCall(PrepareLocal(u.data(), PETSC_FALSE, f.data(), active));
  PetscCall(f.Restore());
  PetscCall(u.Restore());
  ++nrhs_;
  PetscCall(PetscLogEventEnd(ev.rhs, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// lp_ (density pass and fields) at the state U, unless the last pass was at this very Vec in this
// very state: an implicit stage asks for F(U) and the Jacobian at U one after the other.
PetscErrorCode Rhs::PrepareAt(Vec U) {
  PetscFunctionBegin;
  PetscInt64 id;
  PetscObjectState st;
  PetscCall(PetscObjectGetId((PetscObject)U, &id));
  PetscCall(PetscObjectStateGet((PetscObject)U, &st));
  if (id == prep_id_ && st == prep_state_) PetscFunctionReturn(0);
  VecArrayRead u;
  PetscCall(u.Get(U));
  PetscCall(PrepareLocal(u.data(), PETSC_TRUE, nullptr));
  PetscCall(u.Restore());
  prep_id_ = id;
  prep_state_ = st;
  PetscFunctionReturn(0);
}

PetscErrorCode Rhs::ComputeFresh(PetscReal t, Vec U, Vec F) {
  PetscFunctionBegin;
  PetscInt n, nu, nf;
  PetscCall(store_.LocalSize(&n));
  PetscCall(VecGetLocalSize(U, &nu));
  PetscCall(VecGetLocalSize(F, &nf));
  PetscCheck(nu == n * lay_.nvar && nf == nu, comm_, PETSC_ERR_ARG_SIZ,
             "state and rate Vecs need %" PetscInt_FMT " local entries (%" PetscInt_FMT " particles x %" PetscInt_FMT "), got %" PetscInt_FMT " and %" PetscInt_FMT,
             n * lay_.nvar, n, lay_.nvar, nu, nf);
  {
    VecArrayRead u;
    SwarmField<PetscReal> aux;
    PetscCall(u.Get(U));
    PetscCall(aux.Get(store_.swarm, fields::kAux));
    PetscCall(BuildHaloFrom(u.data(), aux.data()));
    PetscCall(aux.Restore());
    PetscCall(u.Restore());
  }
  PetscCall(Compute(t, U, F));
  PetscFunctionReturn(0);
}

// Saitoh & Makino (2009) time-step limiter over the pairs of the last evaluation: for each particle
// i it evaluated and each neighbour j within the kernel support (r_ij < R max(h_i, h_j), not the
// list's skin, so that no bin depends on the list's reach), need_i >= k_j - gap and
// need_j >= k_i - gap (k: the bin index of each owned particle, need: owned, raised in place;
// ghosts' bounds go to their owners).
PetscErrorCode Rhs::NeighbourBinBound(const PetscReal *k_owned, PetscReal gap, PetscReal *need_owned) {
  PetscFunctionBegin;
  const PetscInt nown = lp_.nown, nloc = lp_.nloc;
  std::vector<PetscReal> &k = bin_k_;
  std::vector<PetscInt> &need = bin_need_;
  ResizeTight(k, nloc);
  AssignTight(need, nloc, (PetscInt)-1);
  std::copy_n(k_owned, nown, k.begin());
  PetscCall(halo_.Bcast(1, k.data(), -1));
  const LocalParticles &L = last_compact_ ? lc_ : lp_;
  auto full = [&](PetscInt c) { return last_compact_ ? perm_[c] : c; };
  PetscCheck((PetscInt)support_.begin.size() == L.nown + 1, comm_, PETSC_ERR_ORDER, "NeighbourBinBound needs the pairs of an evaluation with step bins (Rhs::SetStepBins)");
  // The bounds k - gap of L's particles and their needs, in L's order, over the pairs within the
  // kernel support that the force pass visited (each once: both sides here).
  ResizeTight(bin_kc_, L.nloc);
  AssignTight(bin_needc_, L.nloc, (PetscInt)-1);
  for (PetscInt c = 0; c < L.nloc; ++c) bin_kc_[c] = (PetscInt)(k[full(c)] - gap);
  const PetscInt *kc = bin_kc_.data(), *J = support_.j.data(), *Jb = support_.begin.data();
  PetscInt *nc = bin_needc_.data();
  for (PetscInt c = 0; c < L.nown; ++c) {
    PetscInt need_i = nc[c];
    for (PetscInt e = Jb[c]; e < Jb[c + 1]; ++e) {
      const PetscInt j = J[e];
      need_i = std::max(need_i, kc[j]);
      nc[j] = std::max(nc[j], kc[c]);
    }
    nc[c] = std::max(nc[c], need_i);
  }
  for (PetscInt c = 0; c < L.nloc; ++c) need[full(c)] = std::max(need[full(c)], nc[c]);
  PetscCall(halo_.ReduceMax(need.data()));
  for (PetscInt p = 0; p < nown; ++p) need_owned[p] = std::max(need_owned[p], (PetscReal)need[p]);
  PetscFunctionReturn(0);
}

bool Rhs::SawPositions(const PetscReal *u, PetscInt n) const {
  if (n != lp_.nown || (PetscInt)lp_.S.size() < n * lay_.nvar) return false;
  for (PetscInt p = 0; p < n; ++p)
    for (int d = 0; d < 3; ++d)
      if (u[p * lay_.nvar + lay_.ix + d] != lp_.S[p * lay_.nvar + lay_.ix + d]) return false;
  return true;
}

PetscErrorCode Rhs::Density(Vec U) {
  PetscFunctionBegin;
  VecArrayRead u;
  PetscCall(u.Get(U));
  PetscCall(PrepareLocal(u.data(), PETSC_TRUE, nullptr));
  PetscCall(u.Restore());
  PetscFunctionReturn(0);
}

// -mhd_smooth_every: B_i <- sum_j B_j (m_j/rho_j) W_ij / sum_j (m_j/rho_j) W_ij (talk notes, "smoothing of the field").
PetscErrorCode Rhs::SmoothMagneticField() {
  PetscFunctionBegin;
  SwarmFieldVec U;
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscCall(Density(U));
  std::vector<PetscReal> Bs(3 * lp_.nown);
  PetscCall(MhdSmoothB(par_, nl_, lp_, Bs.data()));
  VecArray u;
  PetscCall(u.Get(U));
  for (PetscInt p = 0; p < lp_.nown; ++p) {
    if (lp_.Q(p, qFlag) != 0) continue;
    const PetscReal f = par_.mhd.induction == Induction::BOverRho ? 1.0 / lp_.Q(p, qRho) : 1.0;
    for (int d = 0; d < 3; ++d) u[p * lay_.nvar + lay_.iB + d] = f * Bs[3 * p + d];
  }
  PetscCall(u.Restore());
  PetscCall(U.Destroy());
  PetscFunctionReturn(0);
}

}  // namespace spmhd
