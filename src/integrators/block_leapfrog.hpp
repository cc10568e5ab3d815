// Individual (block) time steps with kick-drift-kick (-ts_type leapfrog -ts_leapfrog_individual),
// as in Phantom, SWIFT and GADGET (Price et al. 2018, PASA 35, e031, sec. 2.3.4): particle i sits
// on bin k_i with step dt_max/2^k_i, the largest power-of-two fraction of the block not above its
// own Courant, force, cleaning-speed and explicit-resistivity limits. In a block the time moves in
// integer ticks (2^30 per block) from one step end to the next; at each, every particle is drifted
// (x += dtau v_half) and predicted (y = y_half + (t - t_i - dt_i/2) F_i), and only the particles
// whose step ends get new density and forces, over neighbours at their predicted state; those get
// the closing kick, a new bin and the opening kick of their next step:
//   y_half = y(t_i) + dt_i/2 F(t_i) ;  y(t_i + dt_i) = y_half + dt_i/2 F(t_i + dt_i).
// Bins move down at once and up by one level at a synchronisation point of the coarser bin. The
// limiter of Saitoh & Makino (2009, ApJ 697, L99) keeps every particle within two bins (a factor 4)
// of its neighbours and wakes an inactive particle at once: its step is cut to the next tick of
// the bin it needs, and its opening kick (and the drift since) corrected to the shorter step
// (Durier & Dalla Vecchia 2012, MNRAS 419, 465). A block ends with every particle synchronised,
// so snapshots, diagnostics, migration and restarts happen between blocks.
#pragma once
#include <petscsys.h>

#include <vector>

#include "core/model.hpp"
#include "rhs/rhs.hpp"

namespace spmhd {

class BlockLeapfrog {
 public:
  static constexpr int kTickBits = 30;  // 2^30 ticks per block: at most 30 bins below the block

  BlockLeapfrog(Model &m, Rhs &rhs, PetscBool limiter) : m_(m), rhs_(rhs), limiter_(limiter) {}
  // After the first evaluation of the run: each particle in the finest bin of itself and its
  // neighbours (then the limiter), stored as its step in aux[aDtBin].
  PetscErrorCode StartBins(PetscReal dt_max);
  // F(U) at the start of a run (before StartBins), in the form every later evaluation has.
  PetscErrorCode FirstRates(PetscReal t, Vec U, Vec F);
  // After a restart from an individual-step snapshot: the finest step of the bins in aux[aDtBin]
  // (or of the limits in aux[aDtLim], which global-step runs of earlier versions wrote; a
  // global-step snapshot now has no bin slots, and the run starts afresh, Stepper::Resume).
  PetscErrorCode ResumeBins();
  // One block of length dt from time t: on return every particle is synchronised at t + dt with
  // its rates F(t + dt) in the swarm field "rate" and its next bin in aux[aDtBin].
  PetscErrorCode Block(PetscReal t, PetscReal dt);
  // The smallest step of the bins now (the halo's margin covers it).
  PetscReal FinestStep() const { return dt_finest_; }
  PetscErrorCode PrintStats(MPI_Comm comm) const;

 private:
  PetscErrorCode Limit(const std::vector<PetscInt> &k, std::vector<PetscReal> *need, PetscReal gap);

  Model &m_;
  Rhs &rhs_;
  PetscBool limiter_;
  PetscReal dt_finest_ = 0;
  // run totals (this rank): substeps, particle evaluations, the evaluations a global step at each
  // block's finest bin would take, and the particle steps per bin
  PetscInt64 nsub_ = 0, nblocks_ = 0, nevals_ = 0, nglobal_ = 0, nwoken_ = 0;
  std::vector<PetscInt64> per_bin_;
  std::vector<PetscReal> kr_;  // Limit's bins as reals
};

}  // namespace spmhd
