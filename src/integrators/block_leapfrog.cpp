#include "integrators/block_leapfrog.hpp"

#include <algorithm>
#include <cmath>

#include <petsctime.h>

#include "core/events.hpp"
#include "core/guards.hpp"

namespace spmhd {

namespace {

// The bin of a particle allowed a step dt_lim in a block of length dt: the smallest k >= 0 with
// dt/2^k <= dt_lim (a relative 1e-12 to spare a step that is one already); kTickBits + 1 when
// even the finest bin is too long.
int BinFor(PetscReal dt_lim, PetscReal dt) {
  int k = 0;
  PetscReal s = dt;
  while (s > dt_lim * (1 + 1e-12) && k <= BlockLeapfrog::kTickBits) {
    s *= 0.5;
    ++k;
  }
  return k;
}

// fn(y, F) on the arrays of the state and rate Vecs (the loops of a substep).
template <class Fn>
PetscErrorCode WithState(Vec U, Vec F, Fn fn) {
  PetscFunctionBegin;
  VecArray ya, fa;
  PetscCall(ya.Get(U));
  PetscCall(fa.Get(F));
  fn(ya.data(), (const PetscReal *)fa.data());
  PetscCall(fa.Restore());
  PetscCall(ya.Restore());
  PetscFunctionReturn(0);
}

}  // namespace

// need_p = max over the neighbour pairs of the last evaluation of k_j - 2 (a factor 4 in step).
PetscErrorCode BlockLeapfrog::Limit(const std::vector<PetscInt> &k, std::vector<PetscReal> *need, PetscReal gap) {
  PetscFunctionBegin;
  kr_.assign(k.begin(), k.end());
  need->assign(k.size(), -1.0);
  PetscCall(rhs_.NeighbourBinBound(kr_.data(), gap, need->data()));
  PetscFunctionReturn(0);
}

// The run starts with each particle in the finest bin of itself and its neighbours, and the
// limiter to convergence around that; each climbs one level per synchronisation of the coarser bin
// (Block) towards its own. Started in their own bins, the neighbours of a hot spot take steps at
// their own limit from the first step on, and the total energy of options/sedov.opts changes by
// 1.6e-2 instead of 4.7e-3 (-nx 32, -sph_cfl 0.3, 2 ranks); started all in the finest bin, the
// cold background climbs through every bin (1.11e6 particle evaluations instead of 7.8e5 at -sph_cfl 0.2,
// the same energy error).
PetscErrorCode BlockLeapfrog::StartBins(PetscReal dt_max) {
  PetscFunctionBegin;
  PetscInt n, kfine = 0;
  PetscCall(m_.store.LocalSize(&n));
  std::vector<PetscInt> k(n);
  {
    SwarmField<PetscReal> aux;
    PetscCall(aux.Get(m_.store.swarm, fields::kAux));
    for (PetscInt p = 0; p < n; ++p) k[p] = BinFor(aux.data()[p * m_.lay.naux + aDtLim], dt_max);
    PetscCall(aux.Restore());
  }
  for (PetscInt p = 0; p < n; ++p) kfine = std::max(kfine, k[p]);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &kfine, 1, MPIU_INT, MPI_MAX, m_.comm));
  std::vector<PetscReal> need;
  PetscCall(Limit(k, &need, 0.0));
  for (PetscInt p = 0; p < n; ++p) k[p] = std::max(k[p], (PetscInt)need[p]);
  for (int pass = 0; limiter_ && pass < 64; ++pass) {
    PetscCall(Limit(k, &need, 2.0));
    PetscInt changed = 0;
    for (PetscInt p = 0; p < n; ++p)
      if (need[p] > k[p]) {
        k[p] = (PetscInt)need[p];
        ++changed;
      }
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &changed, 1, MPIU_INT, MPI_SUM, m_.comm));
    if (!changed) break;
  }
  dt_finest_ = std::ldexp(dt_max, -(int)kfine);
  SwarmField<PetscReal> aux;
  PetscCall(aux.Get(m_.store.swarm, fields::kAux));
  for (PetscInt p = 0; p < n; ++p) aux.data()[p * m_.lay.naux + aDtBin] = std::ldexp(dt_max, -(int)k[p]);
  PetscCall(aux.Restore());
  PetscFunctionReturn(0);
}

// The first evaluation of a run: every particle active, all in one bin with no step completed, so
// that the conduction stays out of the rates of the first opening kick as of every later one
// (Rhs::UExchange) and nothing is exchanged yet.
PetscErrorCode BlockLeapfrog::FirstRates(PetscReal t, Vec U, Vec F) {
  PetscFunctionBegin;
  PetscInt n;
  PetscCall(m_.store.LocalSize(&n));
  const std::vector<PetscReal> kb(2 * n, 0.0);
  const std::vector<char> all(n, 1);
  rhs_.SetStepBins(kb.data());
  const PetscErrorCode ierr = rhs_.ComputeActive(t, U, F, &all);
  rhs_.SetStepBins(nullptr);
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

PetscErrorCode BlockLeapfrog::ResumeBins() {
  PetscFunctionBegin;
  PetscInt n;
  PetscCall(m_.store.LocalSize(&n));
  SwarmField<PetscReal> aux;
  PetscCall(aux.Get(m_.store.swarm, fields::kAux));
  PetscReal finest = PETSC_MAX_REAL;
  for (PetscInt p = 0; p < n; ++p) {
    const PetscReal *a = aux.data() + p * m_.lay.naux;
    finest = std::min(finest, a[aDtBin] > 0 ? a[aDtBin] : a[aDtLim]);
  }
  PetscCall(aux.Restore());
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &finest, 1, MPIU_REAL, MPI_MIN, m_.comm));
  dt_finest_ = finest;
  PetscFunctionReturn(0);
}

PetscErrorCode BlockLeapfrog::Block(PetscReal t_block, PetscReal dt) {
  PetscFunctionBegin;
  const StateLayout &lay = m_.lay;
  const PetscInt nv = lay.nvar, ix = lay.ix, iv = lay.iv, dim = m_.par.dim;
  const PetscInt64 T = (PetscInt64)1 << kTickBits;
  const PetscReal unit = dt / (PetscReal)T;
  PetscInt n;
  PetscCall(m_.store.LocalSize(&n));
  std::vector<PetscInt> k(n);
  std::vector<PetscInt64> t0(n, 0), len(n);
  {
    SwarmField<PetscReal> aux;
    PetscCall(aux.Get(m_.store.swarm, fields::kAux));
    const PetscReal *a = aux.data();
    PetscInt bad = -1;
    for (PetscInt p = 0; p < n; ++p) {
      // the bin's step the last block left (or the particle's own limit: an earlier version's global-step snapshot)
      const PetscReal dtb = a[p * m_.lay.naux + aDtBin] > 0 ? a[p * m_.lay.naux + aDtBin] : a[p * m_.lay.naux + aDtLim];
      if (!(dtb > 0)) bad = p;
      k[p] = BinFor(dtb, dt);
      if (k[p] > kTickBits) bad = p;
      len[p] = T >> std::min<PetscInt>(k[p], kTickBits);
    }
    PetscCall(aux.Restore());
    PetscInt anybad = bad >= 0 ? 1 : 0;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &anybad, 1, MPIU_INT, MPI_MAX, m_.comm));
    PetscCheck(!anybad, m_.comm, PETSC_ERR_FP,
               "individual time steps: a particle needs a step below dt_max/2^%d = %g at t = %g (or the restart snapshot holds no step limits)",
               kTickBits, (double)std::ldexp(dt, -kTickBits), (double)t_block);
  }
  SwarmFieldVec U, F;
  PetscCall(U.Create(m_.store.swarm, fields::kState));
  PetscCall(F.Create(m_.store.swarm, fields::kRate));
  std::vector<PetscReal> yh(n * nv);  // the state after the opening kick of each particle's step (velocities: v_half)
  std::vector<PetscReal> vh(3 * n);   // its v_half, contiguous for the drift of every particle
  std::vector<char> active(n, 0);
  std::vector<PetscInt> act;          // the active particles of the substep
  auto kick = [&](PetscInt p, PetscReal *y, const PetscReal *f, PetscReal half) {  // non-position slots
    for (PetscInt c = 0; c < nv; ++c)
      if (c < ix || c >= ix + 3) yh[p * nv + c] = y[p * nv + c] + half * f[p * nv + c];
    for (int d = 0; d < 3; ++d) vh[3 * p + d] = yh[p * nv + iv + d];
  };
  PetscCall(WithState(U, F, [&](PetscReal *y, const PetscReal *f) {
    for (PetscInt p = 0; p < n; ++p) kick(p, y, f, 0.5 * (PetscReal)len[p] * unit);
  }));
  if ((PetscInt)per_bin_.size() < kTickBits + 1) per_bin_.assign(kTickBits + 1, 0);
  PetscInt kmax = 0;
  for (PetscInt p = 0; p < n; ++p) kmax = std::max(kmax, k[p]);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &kmax, 1, MPIU_INT, MPI_MAX, m_.comm));
  PetscInt kmax_block = kmax;
  PetscInt64 tick = 0, nsub_block = 0;
  std::vector<PetscReal> dtlim(n), need, kb(2 * n);  // kb: Rhs::SetStepBins
  // The predictor of each particle at the coming evaluation, y = y_half + w F outside the position
  // slots (Rhs::SetPredictor: taken only where the evaluation reads it); pred: this particle's
  // slots of U hold it (the conduction or the limiter needed them).
  std::vector<PetscReal> w(n);
  std::vector<char> pred(n);
  auto predict = [&](PetscInt p, PetscReal *y, const PetscReal *f) {
    if (!pred[p]) Rhs::Predict(lay, &yh[p * nv], w[p], f + p * nv, y + p * nv);
    pred[p] = 1;
  };
  PetscLogDouble wall_line;
  PetscCall(PetscTime(&wall_line));
  PetscInt64 tend = T;  // the earliest end of a step on this rank (then kept by the loop that starts the steps)
  for (PetscInt p = 0; p < n; ++p) tend = std::min(tend, t0[p] + len[p]);
  while (tick < T) {
    PetscInt64 tnext = tend;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &tnext, 1, MPIU_INT64, MPI_MIN, m_.comm));
    const PetscReal dtau = (PetscReal)(tnext - tick) * unit;
    PetscInt64 nact = 0;
    PetscCall(PetscLogEventBegin(ev.substep, 0, 0, 0, 0));
    act.clear();
    PetscCall(WithState(U, F, [&](PetscReal *y, const PetscReal *f) {
      for (PetscInt p = 0; p < n; ++p) {
        PetscReal *s = y + p * nv;
        for (PetscInt d = 0; d < dim; ++d) s[ix + d] += dtau * vh[3 * p + d];  // drift with v_half
        // predicted to tnext: y_half + (t - t_i - dt_i/2) F_i (the closing-kick predictor at the step's end)
        w[p] = 0.5 * (PetscReal)(2 * (tnext - t0[p]) - len[p]) * unit;
        pred[p] = 0;
        active[p] = t0[p] + len[p] == tnext ? 1 : 0;
        nact += active[p];
        kb[2 * p] = (PetscReal)k[p];
        kb[2 * p + 1] = active[p] ? (PetscReal)len[p] * unit : 0.0;
        if (active[p]) ++per_bin_[k[p]], act.push_back(p);
      }
    }));
    PetscCall(PetscLogEventEnd(ev.substep, 0, 0, 0, 0));
    rhs_.SetStepBins(kb.data());
    rhs_.SetPredictor(yh.data(), w.data());
    const PetscErrorCode ierr = rhs_.ComputeActive(t_block + (PetscReal)tnext * unit, U, F, &active);
    rhs_.SetStepBins(nullptr);  // (kb, yh and w are this block's)
    rhs_.SetPredictor(nullptr, nullptr);
    PetscCall(ierr);
    ++nsub_;
    nevals_ += nact;
    tick = tnext;
    // closing kick of the evaluated particles and their new bins
    PetscCall(PetscLogEventBegin(ev.substep, 0, 0, 0, 0));
    {
      SwarmField<PetscReal> aux;
      PetscCall(aux.Get(m_.store.swarm, fields::kAux));
      for (const PetscInt p : act) dtlim[p] = aux.data()[p * m_.lay.naux + aDtLim];
      PetscCall(aux.Restore());
    }
    PetscInt bad = 0;
    PetscCall(WithState(U, F, [&](PetscReal *y, const PetscReal *f) {
      for (const PetscInt p : act) {
        for (PetscInt c = 0; c < nv; ++c)
          if (c < ix || c >= ix + 3) y[p * nv + c] = yh[p * nv + c] + 0.5 * (PetscReal)len[p] * unit * f[p * nv + c];
        const int kn = BinFor(dtlim[p], dt);
        if (kn > kTickBits) bad = 1;
        if (kn > k[p]) k[p] = kn;  // down at once
        else if (kn < k[p] && tick % (T >> (k[p] - 1)) == 0) --k[p];  // up one level where the coarser bin is synchronised
      }
      // The conduction over the steps that end now (each pair's over its finer one's step), added
      // to u (to the half-step state too of an inactive particle, from which its state is predicted).
      const std::vector<PetscReal> &du = rhs_.UExchange();
      if (!du.empty())
        for (PetscInt p = 0; p < n; ++p) {
          if (du[p] == 0) continue;
          if (!active[p]) predict(p, y, f);
          y[p * nv + lay.iu] += du[p];
          if (!active[p]) yh[p * nv + lay.iu] += du[p];
        }
    }));
    PetscCall(PetscLogEventEnd(ev.substep, 0, 0, 0, 0));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &bad, 1, MPIU_INT, MPI_MAX, m_.comm));
    PetscCheck(!bad, m_.comm, PETSC_ERR_FP, "individual time steps: a particle needs a step below dt_max/2^%d = %g at t = %g", kTickBits,
               (double)std::ldexp(dt, -kTickBits), (double)(t_block + (PetscReal)tick * unit));
    PetscCall(PetscLogEventBegin(ev.limiter, 0, 0, 0, 0));
    if (limiter_) PetscCall(Limit(k, &need, 2.0));
    PetscCall(PetscLogEventEnd(ev.limiter, 0, 0, 0, 0));
    PetscCall(PetscLogEventBegin(ev.substep, 0, 0, 0, 0));
    kmax = 0;
    tend = T;
    PetscCall(WithState(U, F, [&](PetscReal *y, const PetscReal *f) {
      for (PetscInt p = 0; p < n; ++p) {
        if (limiter_ && need[p] > k[p]) {
          const PetscInt kneed = std::min<PetscInt>((PetscInt)need[p], kTickBits);
          if (!active[p]) {
            // Woken (Durier & Dalla Vecchia 2012): its step ends now, at tick, with its last rates
            // F_i held over [t_i, tick] (the predicted state, and the positions of that constant
            // acceleration), and a new step starts to the next tick te of bin kneed, opening with
            // the same rates; te closes it with new ones.
            const PetscInt64 d = T >> kneed, te = (tick / d + 1) * d;
            if (te < t0[p] + len[p]) {
              predict(p, y, f);
              const PetscReal *fp = f + p * nv;
              PetscReal *sp = y + p * nv;
              const PetscReal dtw = (PetscReal)(tick - t0[p]) * unit;  // the step so far
              for (PetscInt dd = 0; dd < dim; ++dd) sp[ix + dd] -= dtw * 0.5 * ((PetscReal)len[p] * unit - dtw) * fp[iv + dd];
              t0[p] = tick;
              len[p] = te - tick;
              kick(p, y, f, 0.5 * (PetscReal)len[p] * unit);
              ++nwoken_;
            }
          }
          k[p] = kneed;
        }
        if (active[p] && tick < T) {  // the opening kick of the next step
          t0[p] = tick;
          len[p] = T >> k[p];
          kick(p, y, f, 0.5 * (PetscReal)len[p] * unit);
        }
        kmax = std::max(kmax, k[p]);
        tend = std::min(tend, t0[p] + len[p]);
      }
    }));
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &kmax, 1, MPIU_INT, MPI_MAX, m_.comm));
    kmax_block = std::max(kmax_block, kmax);
    PetscCall(PetscLogEventEnd(ev.substep, 0, 0, 0, 0));
    rhs_.SetStepHint(std::ldexp(dt, -(int)kmax));
    ++nsub_block;
    PetscLogDouble now;
    PetscCall(PetscTime(&now));
    if (!m_.ctl.quiet && now - wall_line > 10 && tick < T) {  // a long block: a line every 10 s
      PetscInt64 ga = nact;
      PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &ga, 1, MPIU_INT64, MPI_SUM, m_.comm));
      PetscCall(PetscPrintf(m_.comm, "  block at t = %g: substep %" PetscInt64_FMT ", t = %.6g (%.1f%% of the block), %" PetscInt64_FMT " particles active, finest bin %" PetscInt_FMT "\n",
                            (double)t_block, nsub_block, (double)(t_block + (PetscReal)tick * unit), 100.0 * (double)tick / (double)T, ga, kmax));
      wall_line = now;
    }
  }
  PetscCall(F.Destroy());
  PetscCall(U.Destroy());
  ++nblocks_;
  nglobal_ += (PetscInt64)n << kmax_block;
  SwarmField<PetscReal> aux;
  PetscCall(aux.Get(m_.store.swarm, fields::kAux));
  for (PetscInt p = 0; p < n; ++p) aux.data()[p * m_.lay.naux + aDtBin] = std::ldexp(dt, -(int)k[p]);
  PetscCall(aux.Restore());
  dt_finest_ = std::ldexp(dt, -(int)kmax);
  PetscFunctionReturn(0);
}

PetscErrorCode BlockLeapfrog::PrintStats(MPI_Comm comm) const {
  PetscFunctionBegin;
  PetscInt64 loc[4] = {nevals_, nglobal_, nwoken_, 0}, glob[4];
  PetscCallMPI(MPI_Allreduce(loc, glob, 4, MPIU_INT64, MPI_SUM, comm));
  std::vector<PetscInt64> bins(per_bin_);
  bins.resize(kTickBits + 1, 0);
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, bins.data(), kTickBits + 1, MPIU_INT64, MPI_SUM, comm));
  PetscCall(PetscPrintf(comm,
                        "individual time steps: %" PetscInt64_FMT " substeps in %" PetscInt64_FMT " blocks, %" PetscInt64_FMT
                        " particle evaluations (a global step at each block's finest bin: %" PetscInt64_FMT ", %.2f times more), %" PetscInt64_FMT " particles woken by the limiter\n",
                        nsub_, nblocks_, glob[0], glob[1], glob[0] > 0 ? (double)glob[1] / (double)glob[0] : 0.0, glob[2]));
  PetscCall(PetscPrintf(comm, "particle steps per bin (k: dt_max/2^k):"));
  for (int b = 0; b <= kTickBits; ++b)
    if (bins[b]) PetscCall(PetscPrintf(comm, " %d:%" PetscInt64_FMT, b, bins[b]));
  PetscCall(PetscPrintf(comm, "\n"));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
