// Ghost particles: copies of other ranks' particles and periodic images within `width` of this
// rank's DMDA block (or within each particle's own reach, and the reach of the few wide particles
// near it: Build with reaches), through one PetscSF (roots: owned particles, leaves: ghost slots appended
// after the owned ones in the local work arrays, one leaf per image with its shift). Built once
// per migration (or when a step outgrows it) and reused by every pass of every RHS evaluation.
#pragma once
#include <petscsf.h>

#include <array>
#include <map>
#include <vector>

#include "particles/store.hpp"

namespace spmhd {

// The squared distance from point y to the axis-aligned box [lo, hi] along the first dim axes (0 inside).
inline PetscReal BoxDistance2(const PetscReal y[3], const PetscReal lo[3], const PetscReal hi[3], int dim) {
  PetscReal d2 = 0;
  for (int d = 0; d < dim; ++d) {
    const PetscReal e = y[d] < lo[d] ? lo[d] - y[d] : (y[d] > hi[d] ? y[d] - hi[d] : 0.0);
    d2 += e * e;
  }
  return d2;
}

class Halo {
 public:
  Halo() = default;
  Halo(const Halo &) = delete;
  Halo &operator=(const Halo &) = delete;
  ~Halo();

  // x: owned positions with stride `stride` (first 3 reals of each record). Every image of an
  // owned particle within `width` of another rank's block (or of this one's, for a periodic image).
  PetscErrorCode Build(const ParticleStore &store, PetscInt nown, const PetscReal *x, PetscInt stride, PetscReal width);
  // The same with a reach per owned particle (reach[p] >= rwide): p's image goes to rank r when
  // it lies within reach[p] of r's block, or within the reach of a wide particle of r (one with a
  // reach above rwide, whose sphere leaves its own block). So a pair of particles closer than the
  // larger of their two reaches always finds each other, and a halo set by a few particles of
  // large h (a hot bubble, a void) is wide only around them.
  PetscErrorCode Build(const ParticleStore &store, PetscInt nown, const PetscReal *x, PetscInt stride, const PetscReal *reach,
                       PetscReal rwide);
  // Fill ghost records (k reals each) of `local` (size (nown + nghost) * k) from the owned ones.
  // If shift_offset >= 0, the ghost's periodic shift is added to reals [shift_offset, +3).
  PetscErrorCode Bcast(PetscInt k, PetscReal *local, PetscInt shift_offset) const;
  // Bcast in two halves, without the shift, so that the exchanges of several arrays overlap: BcastBegin on
  // each, then BcastEnd on each (with the same k and array).
  PetscErrorCode BcastBegin(PetscInt k, PetscReal *local) const;
  PetscErrorCode BcastEnd(PetscInt k, PetscReal *local) const;
  // Only the reals [c0, c0 + nc) of each row of k (the rest of the ghosts' rows stays as it was),
  // the shift added to [shift_offset, +3) of those (>= 0); every ghost.
  PetscErrorCode BcastColumns(PetscInt k, PetscInt c0, PetscInt nc, PetscReal *local, PetscInt shift_offset = -1) const;
  // Bcast, ReduceMax and ReduceSum then take only these ghosts (numbers 0 .. NumGhosts() - 1;
  // the others' entries stay as they were) until SelectAll or a new Build.
  PetscErrorCode Select(const std::vector<PetscInt> &ghosts);
  PetscErrorCode SelectAll();
  // The reverse, one integer per particle: each owned entry of `local` becomes the largest of
  // itself and its ghosts' entries (on every rank that holds one).
  PetscErrorCode ReduceMax(PetscInt *local) const;
  // The same with sums of one real per particle: each owned entry gains its ghosts' entries.
  PetscErrorCode ReduceSum(PetscReal *local) const;
  PetscInt NumOwned() const { return nown_; }
  PetscInt NumGhosts() const { return nghost_; }
  PetscReal Width() const { return width_; }  // the largest reach
  PetscInt NumWide() const { return nwide_; }  // wide particles of all ranks (Build with reaches)
  const std::array<PetscReal, 3> &Shift(PetscInt g) const { return shift_[g]; }

 private:
  PetscErrorCode Reset();
  PetscErrorCode Unit(PetscInt k, MPI_Datatype *t) const;
  PetscSF Sf() const { return sub_ ? sub_ : sf_; }
  template <class T>
  PetscErrorCode ReduceGhosts(T *local, std::vector<T> &leaf, MPI_Datatype type, MPI_Op op) const;
  PetscSF sf_ = nullptr;
  PetscSF sub_ = nullptr;           // Select's ghosts only
  std::vector<PetscInt> sel_;       // and their numbers
  PetscInt nown_ = 0, nghost_ = 0;
  PetscReal width_ = 0;
  PetscInt nwide_ = 0;
  std::vector<std::array<PetscReal, 3>> shift_;
  mutable std::map<PetscInt, MPI_Datatype> units_;
  mutable std::vector<PetscInt> leaf_;  // ReduceMax's copy of the leaves
  mutable std::vector<PetscReal> leafr_;  // and ReduceSum's
  mutable std::vector<PetscReal> cols_;   // BcastColumns' columns (kept: a new one each call costs its pages)
};

}  // namespace spmhd
