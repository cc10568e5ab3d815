// Binning of owned + ghost particles into bins aligned with the DMDA's cells (sized by the median
// h; the search of a bin scans, row by row, the runs of bins within reach of its largest h or
// theirs) and the neighbour list of each owned particle (Begin(i)..End(i) in one array),
// built once per RHS evaluation and shared by the density and force passes. A pair (i, j) is
// listed when r_ij < R (1 + skin) max(h_i, h_j), so the list stays valid for gather (h_i) and
// scatter (h_j) sums while no h grows by more than the skin factor.
#pragma once
#include <petscsys.h>

#include <vector>

namespace spmhd {

// The particles that can pair with a marked one: keep[j] != 0 for every j (of nloc) with
// r_ij < radius max(h_i, h_j) for some marked i (the marked ones included), and some more. Cells
// of a coarse grid (side radius times the mean h) are kept when a marked particle's reach
// (radius times the largest marked h of its cell) or one of theirs (the cell's largest h) spans
// the cell distance between them; individual time steps search only around the active particles.
class ReachMask {
 public:
  void Mark(int dim, PetscInt nloc, const PetscReal *x, PetscInt stride, const PetscReal *h, const char *mark, PetscReal radius, char *keep);

 private:
  std::vector<PetscInt> cell_, sat_;        // each particle's cell; prefix sums of the marked cells
  std::vector<PetscReal> hall_, hmark_;     // per cell: the largest h, the largest marked h (-1: none)
  std::vector<char> near_;                  // the cell is kept
};

class NeighbourList {
 public:
  // x: positions of nloc particles with stride `stride`; h: smoothing lengths (nloc);
  // radius: kernel support in units of h, times (1 + skin). Lists are built for i < nown.
  // origin, cell: corner and cell sizes of the grid the bins are aligned with (ParticleStore::OrderCellSize); pairs_hint: the
  // expected pairs per owned particle (sizes the list's memory at the first build).
  PetscErrorCode Build(int dim, PetscInt nown, PetscInt nloc, const PetscReal *x, PetscInt stride, const PetscReal *h,
                       PetscReal radius, const PetscReal origin[3], const PetscReal cell[3], PetscReal pairs_hint);
  PetscInt Begin(PetscInt i) const { return begin_[i]; }
  PetscInt End(PetscInt i) const { return end_[i]; }
  const PetscInt *Data() const { return nbr_.data(); }
  PetscInt NumPairs() const { return npairs_; }
  // h values the list was built with (the validity check compares new h against these).
  const std::vector<PetscReal> &BuildH() const { return hbuild_; }
  // Reuse of the list for later RHS evaluations of a step (same particles, moved by at most delta):
  // a pair it lacks had r >= radius max(h_build) then, so it stays out of every kernel support while
  // each h <= (1 + skin) h_build - 2 delta / R (R the kernel radius). Track() measures delta
  // (false if the particle count changed); Reach() is that bound on h_i (h_build (1 + skin) right
  // after a build).
  bool Track(PetscInt nloc, const PetscReal *x, PetscInt stride, PetscReal kernel_radius);
  PetscReal Reach(PetscInt i, PetscReal skin) const { return hbuild_[i] * (1 + skin) - shrink_; }

 private:
  std::vector<PetscInt> begin_, end_, nbr_, cell_start_, cell_items_, bin_of_, fill_;  // reused across builds
  std::vector<PetscReal> hbuild_, cell_hmax_, xbin_, hbin_;  // xbin_: x, y, z in bin order, one block each
  std::vector<PetscInt> runs_, cand_m_, cand_id_;  // runs_: [q0, q1) pairs of the bins within reach of a bin
  std::vector<PetscReal> row_hmax_;               // the largest h of each row of bins along x
  std::vector<char> cell_owned_;                  // the bin holds an owned particle
  std::vector<PetscReal> cand_x_;                   // a bin's candidates: x, y, z, reach^2, one block each
  int dim_ = 3;
  PetscReal shrink_ = 0;
  PetscInt npairs_ = 0;
};

}  // namespace spmhd
