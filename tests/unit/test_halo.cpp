// Unit test of the halo (src/parallel/halo.*) on 1, 2 and 4 ranks: a cubic lattice of 12^3
// particles in the periodic unit box, a halo of width 0.2 (periodic images of a rank's own
// particles included):
//  - Bcast: every ghost row holds its owner's id and the owner's position plus the ghost's
//    periodic shift, exactly; every ghost lies within the width of this rank's box, and every
//    lattice image within 0.9 of the width of the box is a ghost here (counted: none missed);
//  - ReduceSum of one per ghost gives each owned particle the number of its ghost copies on all
//    ranks, and ReduceMax of each ghost's rank the largest such rank (both against the counts by
//    id summed over the ranks), after a Bcast of one real (the unit PetscSF must not reuse for the
//    sum: the MPI_ERR_OP of a contiguous type);
//  - Select (every other ghost): Bcast, its shift, ReduceSum and ReduceMax touch only the selected
//    ghosts, and SelectAll returns to every ghost;
//  - a reach per particle (a wide bubble of reach 0.3 around (0.5, 0.5, 0.35) in particles of
//    reach 0.08): every lattice image closer to one of this rank's particles than the larger of
//    their two reaches is a ghost here (none missed), and every ghost lies within its own reach of
//    this rank's box or within the reach of one of this rank's wide particles (none superfluous),
//    so that the halo is narrow away from the bubble.
#include "parallel/halo.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "check.hpp"
#include "particles/store.hpp"

using unit_check::Check;

namespace {

constexpr int kN = 12;  // particles per axis
constexpr PetscReal kWidth = 0.2;

// Lattice position of particle id (cell centres of a kN^3 grid of the unit box).
void Position(PetscInt64 id, PetscReal x[3]) {
  const PetscInt64 i = id % kN, j = (id / kN) % kN, k = id / (kN * kN);
  x[0] = (i + 0.5) / kN, x[1] = (j + 0.5) / kN, x[2] = (k + 0.5) / kN;
}

// The reach of particle id in the test of a reach per particle: a wide bubble in narrow particles.
constexpr PetscReal kReachSmall = 0.08;
PetscReal Reach(PetscInt64 id) {
  PetscReal x[3];
  Position(id, x);
  const PetscReal c[3] = {0.5, 0.5, 0.35};
  PetscReal d2 = 0;
  for (int d = 0; d < 3; ++d) d2 += (x[d] - c[d]) * (x[d] - c[d]);
  return d2 < 0.2 * 0.2 ? 0.3 : kReachSmall;
}

PetscReal BoxDistance(const PetscReal y[3], const PetscReal lo[3], const PetscReal hi[3]) {
  PetscReal d2 = 0;
  for (int d = 0; d < 3; ++d) {
    const PetscReal e = y[d] < lo[d] ? lo[d] - y[d] : (y[d] > hi[d] ? y[d] - hi[d] : 0.0);
    d2 += e * e;
  }
  return std::sqrt(d2);
}

// fn(id, y, self) for every particle id and each of its 27 lattice images y (self: no shift).
template <class Fn>
void ForEachImage(PetscInt64 N, Fn fn) {
  for (PetscInt64 id = 0; id < N; ++id) {
    PetscReal x[3];
    Position(id, x);
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int c = -1; c <= 1; ++c) {
          const PetscReal y[3] = {x[0] + a, x[1] + b, x[2] + c};
          fn(id, y, a == 0 && b == 0 && c == 0);
        }
  }
}

// Some ghost row (x, y, z, id; after the n owned rows) is particle id at y.
bool HasGhost(const std::vector<PetscReal> &row, PetscInt n, PetscInt ng, PetscInt64 id, const PetscReal y[3]) {
  for (PetscInt g = 0; g < ng; ++g) {
    const PetscReal *r = &row[4 * (n + g)];
    if ((PetscInt64)r[3] == id && r[0] == y[0] && r[1] == y[1] && r[2] == y[2]) return true;
  }
  return false;
}

PetscErrorCode Run(MPI_Comm comm) {
  PetscFunctionBegin;
  PetscMPIInt rank, size;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  spmhd::Domain dom;
  spmhd::ParticleStore store;
  PetscCall(store.Create(comm, dom, {{0, 0, 0}}, {{1, 1, 1}}, 0.25, 3, 1, nullptr));
  const PetscInt64 N = (PetscInt64)kN * kN * kN;
  if (rank == 0) {
    std::vector<PetscReal> x(3 * N), m(N, 1.0), aux(N, 0.0);
    std::vector<PetscInt64> gid(N);
    std::vector<PetscInt> flag(N, 0);
    for (PetscInt64 p = 0; p < N; ++p) Position(p, &x[3 * p]), gid[p] = p;
    PetscCall(store.Add((PetscInt)N, x.data(), gid.data(), m.data(), flag.data(), aux.data()));
  }
  PetscBool changed;
  PetscCall(store.Migrate(&changed));
  PetscInt n;
  PetscCall(store.LocalSize(&n));
  std::vector<PetscReal> xs(3 * n);
  std::vector<PetscInt64> ids(n);
  {
    spmhd::SwarmField<PetscReal> s;
    spmhd::SwarmField<PetscInt64> g;
    PetscCall(s.Get(store.swarm, spmhd::fields::kState));
    PetscCall(g.Get(store.swarm, spmhd::fields::kGid));
    std::copy(s.data(), s.data() + 3 * n, xs.begin());
    std::copy(g.data(), g.data() + n, ids.begin());
    PetscCall(g.Restore());
    PetscCall(s.Restore());
  }
  spmhd::Halo halo;
  PetscCall(halo.Build(store, n, xs.data(), 3, kWidth));
  const PetscInt ng = halo.NumGhosts(), nloc = n + ng;
  const std::string tag = "np " + std::to_string(size) + ", rank " + std::to_string(rank);

  // Rows (x, y, z, id): the ghosts' from their owners, the positions shifted.
  std::vector<PetscReal> row(4 * (size_t)nloc, -1.0);
  for (PetscInt p = 0; p < n; ++p) {
    for (int d = 0; d < 3; ++d) row[4 * p + d] = xs[3 * p + d];
    row[4 * p + 3] = (PetscReal)ids[p];
  }
  PetscCall(halo.Bcast(4, row.data(), 0));
  PetscReal lo[3], hi[3];
  store.RankBox(rank, lo, hi);
  long wrong = 0, outside = 0;
  std::vector<PetscReal> count(N, 0.0), maxrank(N, -1.0);
  for (PetscInt g = 0; g < ng; ++g) {
    const PetscReal *r = &row[4 * (n + g)];
    const PetscInt64 id = (PetscInt64)r[3];
    PetscReal x[3];
    Position(id, x);
    const auto &sh = halo.Shift(g);
    for (int d = 0; d < 3; ++d) wrong += r[d] != x[d] + sh[d];
    outside += BoxDistance(r, lo, hi) >= kWidth;
    count[id] += 1;
    maxrank[id] = std::max(maxrank[id], (PetscReal)rank);
  }
  Check(wrong == 0, tag + ": every ghost row is its owner's position plus its shift (" + std::to_string(wrong) + " wrong)");
  Check(outside == 0, tag + ": every ghost lies within the width of the rank's box (" + std::to_string(outside) + " outside)");
  // Every lattice image well within the width is a ghost here (or one of the rank's own particles).
  long missed = 0;
  ForEachImage(N, [&](PetscInt64 id, const PetscReal y[3], bool self) {
    const PetscReal dist = BoxDistance(y, lo, hi);
    if (dist >= 0.9 * kWidth || (self && dist == 0)) return;
    missed += !HasGhost(row, n, ng, id, y);
  });
  Check(missed == 0, tag + ": every lattice image within 0.9 of the width is a ghost (" + std::to_string(missed) + " missed)");
  Check(ng > 0, tag + ": the halo holds ghosts");

  // One real first (the unit PetscSF then holds), then the reductions.
  std::vector<PetscReal> one(nloc, 0.0);
  for (PetscInt p = 0; p < n; ++p) one[p] = (PetscReal)ids[p];
  PetscCall(halo.Bcast(1, one.data(), -1));
  long bad1 = 0;
  for (PetscInt g = 0; g < ng; ++g) bad1 += one[n + g] != row[4 * (n + g) + 3];
  Check(bad1 == 0, tag + ": Bcast of one real gives each ghost its owner's value");
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, count.data(), (int)N, MPIU_REAL, MPI_SUM, comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, maxrank.data(), (int)N, MPIU_REAL, MPI_MAX, comm));
  std::vector<PetscReal> sum(nloc, 0.0);
  for (PetscInt g = 0; g < ng; ++g) sum[n + g] = 1.0;
  PetscCall(halo.ReduceSum(sum.data()));
  std::vector<PetscInt> mx(nloc, -1);
  for (PetscInt g = 0; g < ng; ++g) mx[n + g] = rank;
  PetscCall(halo.ReduceMax(mx.data()));
  long badsum = 0, badmax = 0;
  for (PetscInt p = 0; p < n; ++p) {
    badsum += sum[p] != count[ids[p]];
    badmax += (PetscReal)mx[p] != std::max(maxrank[ids[p]], -1.0);
  }
  Check(badsum == 0, tag + ": ReduceSum gives each particle the number of its ghost copies on all ranks (" + std::to_string(badsum) + " wrong)");
  Check(badmax == 0, tag + ": ReduceMax gives each particle the largest rank holding a copy (" + std::to_string(badmax) + " wrong)");

  // Every other ghost selected.
  std::vector<PetscInt> sel;
  for (PetscInt g = 0; g < ng; g += 2) sel.push_back(g);
  PetscCall(halo.Select(sel));
  std::vector<PetscReal> row2(4 * (size_t)nloc, -7.0);
  for (PetscInt p = 0; p < n; ++p) std::copy(&row[4 * p], &row[4 * p + 4], &row2[4 * p]);
  PetscCall(halo.Bcast(4, row2.data(), 0));
  long badsel = 0, touched = 0;
  for (PetscInt g = 0; g < ng; ++g) {
    const PetscReal *r2 = &row2[4 * (n + g)], *r = &row[4 * (n + g)];
    if (g % 2 == 0)
      for (int d = 0; d < 4; ++d) badsel += r2[d] != r[d];
    else
      for (int d = 0; d < 4; ++d) touched += r2[d] != -7.0;
  }
  Check(badsel == 0, tag + ": with Select, the selected ghosts get their rows and shifts (" + std::to_string(badsel) + " wrong)");
  Check(touched == 0, tag + ": with Select, the other ghosts keep theirs (" + std::to_string(touched) + " changed)");
  std::vector<PetscReal> csel(N, 0.0);
  for (PetscInt g = 0; g < ng; g += 2) csel[(PetscInt64)row[4 * (n + g) + 3]] += 1;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, csel.data(), (int)N, MPIU_REAL, MPI_SUM, comm));
  std::fill(sum.begin(), sum.end(), 0.0);
  for (PetscInt g = 0; g < ng; ++g) sum[n + g] = 1.0;  // the unselected ones must not count
  PetscCall(halo.ReduceSum(sum.data()));
  long badss = 0;
  for (PetscInt p = 0; p < n; ++p) badss += sum[p] != csel[ids[p]];
  Check(badss == 0, tag + ": with Select, ReduceSum takes the selected ghosts only (" + std::to_string(badss) + " wrong)");
  PetscCall(halo.SelectAll());
  std::fill(sum.begin(), sum.end(), 0.0);
  for (PetscInt g = 0; g < ng; ++g) sum[n + g] = 1.0;
  PetscCall(halo.ReduceSum(sum.data()));
  long badall = 0;
  for (PetscInt p = 0; p < n; ++p) badall += sum[p] != count[ids[p]];
  Check(badall == 0, tag + ": after SelectAll, ReduceSum takes every ghost again (" + std::to_string(badall) + " wrong)");

  // A reach per particle.
  {
    std::vector<PetscReal> reach(n);
    for (PetscInt p = 0; p < n; ++p) reach[p] = Reach(ids[p]);
    spmhd::Halo hr;
    PetscCall(hr.Build(store, n, xs.data(), 3, reach.data(), kReachSmall));
    const PetscInt ngr = hr.NumGhosts(), nlr = n + ngr;
    std::vector<PetscReal> rr(4 * (size_t)nlr, -1.0);
    for (PetscInt p = 0; p < n; ++p) std::copy(&row[4 * p], &row[4 * p + 4], &rr[4 * p]);
    PetscCall(hr.Bcast(4, rr.data(), 0));
    long missing = 0, extra = 0;
    ForEachImage(N, [&](PetscInt64 id, const PetscReal y[3], bool self) {
      bool owned_here = false, pairs = false;
      for (PetscInt p = 0; p < n; ++p) {
        if (ids[p] == id && self) {
          owned_here = true;
          continue;
        }
        PetscReal d2 = 0;
        for (int d = 0; d < 3; ++d) d2 += (xs[3 * p + d] - y[d]) * (xs[3 * p + d] - y[d]);
        pairs = pairs || std::sqrt(d2) < 0.999 * std::max(reach[p], Reach(id));
      }
      if (pairs && !owned_here) missing += !HasGhost(rr, n, ngr, id, y);
    });
    for (PetscInt g = 0; g < ngr; ++g) {
      const PetscReal *r = &rr[4 * (n + g)];
      bool ok = BoxDistance(r, lo, hi) < Reach((PetscInt64)r[3]);
      for (PetscInt p = 0; p < n && !ok; ++p) {
        if (reach[p] <= kReachSmall) continue;
        PetscReal d2 = 0;
        for (int d = 0; d < 3; ++d) d2 += (xs[3 * p + d] - r[d]) * (xs[3 * p + d] - r[d]);
        ok = std::sqrt(d2) < reach[p];
      }
      extra += !ok;
    }
    Check(missing == 0, tag + ": with a reach per particle, every image closer to a particle here than the larger reach is a ghost (" + std::to_string(missing) + " missed)");
    Check(extra == 0, tag + ": with a reach per particle, every ghost is within its reach of the box or of a wide particle here (" + std::to_string(extra) + " superfluous)");
    Check(ngr < ng, tag + ": the halo with reaches (" + std::to_string(ngr) + " ghosts) is narrower than the uniform one of width 0.2 (" + std::to_string(ng) + ")");
  }
  PetscCall(store.Destroy());
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  PetscCall(Run(PETSC_COMM_WORLD));
  int fail = unit_check::g_fail, any;
  MPI_Allreduce(&fail, &any, 1, MPI_INT, MPI_MAX, PETSC_COMM_WORLD);
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const int rc = rank == 0 ? unit_check::Report("halo") : (unit_check::g_fail ? unit_check::Report("halo") : 0);
  PetscCall(PetscFinalize());
  return any ? 1 : rc;
}
