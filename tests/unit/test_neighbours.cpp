// Unit test for src/neighbours/neighbour_list.hpp against brute force, on particles scattered at
// random with h varying by a factor 8 (a hot bubble in a cold medium), in 2D and 3D:
//  - NeighbourList::Build lists for each owned particle exactly the j != i with
//    r_ij < radius max(h_i, h_j) (the mismatches counted: none allowed);
//  - ReachMask::Mark keeps every particle that can pair with a marked one (missed ones counted:
//    none allowed), and for a compact marked cluster keeps well under all of them (it prunes);
//  - both take no particles (a rank without active ones) and particles that all coincide;
//  - the packing of the lists (PackedIds) gives back index differences of each length, 1 to 4
//    bytes, up to 2^30 either way, for every count (whole and partial control bytes), and takes the
//    bytes that its lengths say.
#include "neighbours/neighbour_list.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "check.hpp"

using unit_check::Check;

namespace {

struct Cloud {
  int dim;
  PetscInt nown, nloc;
  std::vector<PetscReal> x;  // stride 3
  std::vector<PetscReal> h;
};

// nloc particles in [0, 1]^dim, the first nown "owned"; h = h0 (1 + 7 exp(-|x - c|^2 / 0.02)).
Cloud MakeCloud(int dim, PetscInt nown, PetscInt nloc, unsigned seed) {
  Cloud c{dim, nown, nloc, std::vector<PetscReal>(3 * nloc, 0.0), std::vector<PetscReal>(nloc)};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<PetscReal> u(0, 1);
  const PetscReal h0 = 1.2 * std::pow(1.0 / nloc, 1.0 / dim);
  for (PetscInt p = 0; p < nloc; ++p) {
    PetscReal r2 = 0;
    for (int d = 0; d < dim; ++d) {
      c.x[3 * p + d] = u(rng);
      r2 += (c.x[3 * p + d] - 0.4) * (c.x[3 * p + d] - 0.4);
    }
    c.h[p] = h0 * (1 + 7 * std::exp(-r2 / 0.02));
  }
  return c;
}

PetscReal Dist2(const Cloud &c, PetscInt i, PetscInt j) {
  PetscReal r2 = 0;
  for (int d = 0; d < c.dim; ++d) r2 += (c.x[3 * i + d] - c.x[3 * j + d]) * (c.x[3 * i + d] - c.x[3 * j + d]);
  return r2;
}

bool Pairs(const Cloud &c, PetscInt i, PetscInt j, PetscReal radius) {
  const PetscReal hij = std::max(c.h[i], c.h[j]);
  return i != j && Dist2(c, i, j) < radius * radius * hij * hij;
}

void TestList(const Cloud &c, PetscReal radius, const std::string &tag) {
  spmhd::NeighbourList nl;
  const PetscReal origin[3] = {0, 0, 0}, box[3] = {1, 1, 1};
  PetscErrorCode ierr = nl.Build(c.dim, c.nown, c.nloc, c.x.data(), 3, c.h.data(), 1, radius, origin, box, 50.0);
  Check(ierr == 0, tag + ": Build returns 0");
  long missing = 0, extra = 0, pairs = 0;
  for (PetscInt i = 0; i < c.nown; ++i) {
    std::set<PetscInt> listed;
    nl.ForEach(i, [&](PetscInt j) { listed.insert(j); });
    if ((PetscInt)listed.size() != nl.Count(i)) ++extra;  // a neighbour listed twice
    for (PetscInt j = 0; j < c.nloc; ++j) {
      const bool want = Pairs(c, i, j, radius);
      pairs += want;
      if (want && !listed.count(j)) ++missing;
      if (!want && listed.count(j)) ++extra;
    }
  }
  Check(missing == 0 && extra == 0 && pairs > 0,
        tag + ": list equals brute force (missing " + std::to_string(missing) + ", extra " + std::to_string(extra) + " of " + std::to_string(pairs) + ")");
}

// mark: which particles are marked; max_kept: the largest kept fraction allowed (1: no bound);
// hall_factor: the bound on every h that Mark gets, over the largest h (a looser bound keeps more).
void TestMask(const Cloud &c, const std::vector<char> &mark, PetscReal radius, double max_kept, const std::string &tag,
              PetscReal hall_factor = 1) {
  spmhd::ReachMask rm;
  std::vector<char> keep(c.nloc, 0);
  std::vector<PetscInt> marked;
  PetscReal hall = 0;
  for (PetscInt p = 0; p < c.nloc; ++p) {
    if (mark[p]) marked.push_back(p);
    hall = std::max(hall, c.h[p]);
  }
  rm.Mark(c.dim, c.nloc, c.x.data(), 3, c.h.data(), 1, marked.data(), (PetscInt)marked.size(), hall * hall_factor, radius, keep.data());
  long missed = 0, kept = 0;
  for (PetscInt j = 0; j < c.nloc; ++j) {
    kept += keep[j] != 0;
    bool need = mark[j] != 0;
    for (size_t m = 0; m < marked.size() && !need; ++m) need = Pairs(c, marked[m], j, radius);
    if (need && !keep[j]) ++missed;
  }
  const double frac = (double)kept / (double)c.nloc;
  Check(missed == 0, tag + ": every particle that pairs with a marked one is kept (missed " + std::to_string(missed) + ")");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", frac);
  Check(frac <= max_kept, tag + ": kept fraction " + buf + " <= " + std::to_string(max_kept));
}

}  // namespace

int main(int argc, char **argv) {
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) return 1;
  const PetscReal radius = 2.0 * 1.03;  // M4 support with a 3% skin
  for (int dim = 2; dim <= 3; ++dim) {
    const std::string tag = std::to_string(dim) + "D";
    const Cloud c = MakeCloud(dim, dim == 2 ? 1500 : 3000, dim == 2 ? 2400 : 5000, 7 + dim);
    TestList(c, radius, tag);
    // 10% marked at random: the kept set must hold their every partner (no pruning bound).
    std::mt19937 rng(11 + dim);
    std::vector<char> mark(c.nloc, 0);
    for (PetscInt p = 0; p < c.nown; ++p) mark[p] = rng() % 10 == 0;
    TestMask(c, mark, radius, 1.0, tag + " random marks");
    // A compact cluster in the cold corner: the mask prunes most of the box.
    std::fill(mark.begin(), mark.end(), 0);
    for (PetscInt p = 0; p < c.nown; ++p) {
      bool in = true;
      for (int d = 0; d < dim; ++d) in = in && c.x[3 * p + d] > 0.85;
      mark[p] = in;
    }
    TestMask(c, mark, radius, 0.2, tag + " cluster marks");
    TestMask(c, mark, radius, 1.0, tag + " cluster marks, h bound 3 times the largest h", 3);
    // A cluster next to the hot bubble: its large-h particles reach the cluster from afar.
    std::fill(mark.begin(), mark.end(), 0);
    for (PetscInt p = 0; p < c.nown; ++p) mark[p] = std::fabs(c.x[3 * p] - 0.62) < 0.03 && std::fabs(c.x[3 * p + 1] - 0.4) < 0.03;
    TestMask(c, mark, radius, 0.75, tag + " marks beside the bubble");
  }
  {  // no particles at all
    spmhd::NeighbourList nl;
    const PetscReal origin[3] = {0, 0, 0}, box[3] = {1, 1, 1};
    Check(nl.Build(3, 0, 0, nullptr, 3, nullptr, 1, radius, origin, box, 50.0) == 0 && nl.NumPairs() == 0, "empty: Build gives no pairs");
    spmhd::ReachMask rm;
    rm.Mark(3, 0, nullptr, 3, nullptr, 1, nullptr, 0, 0, radius, nullptr);
    Check(true, "empty: ReachMask::Mark returns");
  }
  {  // 40 particles at one point, one marked: each lists the 39 others, all are kept
    Cloud c{3, 40, 40, std::vector<PetscReal>(120, 0.25), std::vector<PetscReal>(40, 0.1)};
    TestList(c, radius, "coincident");
    std::vector<char> mark(40, 0);
    mark[7] = 1;
    TestMask(c, mark, radius, 1.0, "coincident");
  }
  {  // the packing round trip: differences at both ends of every length, both ways, any count
    std::vector<PetscInt> ids;
    const PetscInt prev = PetscInt(1) << 30;
    PetscInt at = prev, zbytes = 0;
    auto add = [&](PetscInt d) {
      at += d;
      ids.push_back(at);
      const std::uint64_t z = d >= 0 ? 2 * (std::uint64_t)d : 2 * (std::uint64_t)(-d) - 1;
      zbytes += 1 + (z >= (1u << 8)) + (z >= (1u << 16)) + (z >= (1u << 24));
    };
    for (PetscInt step : {0, 1, 127, 128, 32767, 32768, 8388607, 8388608, (PetscInt(1) << 30) - 1}) {
      add(step), add(-step);          // out and back
      if (step) add(-step), add(step);
    }
    bool same = true;
    for (PetscInt n = 0; n <= (PetscInt)ids.size(); ++n) {  // every count: whole and partial control bytes
      std::vector<unsigned char> buf(spmhd::PackedIds::Bytes(n));
      const unsigned char *end = spmhd::PackedIds::Pack(ids.data(), n, prev, buf.data());
      std::vector<PetscInt> back;
      spmhd::PackedIds::Unpack(buf.data(), n, prev, [&](PetscInt id) { back.push_back(id); });
      same = same && back == std::vector<PetscInt>(ids.begin(), ids.begin() + n) && end <= buf.data() + buf.size() - 3;
    }
    Check(same, "packing: the first n of " + std::to_string(ids.size()) + " indices come back unchanged, for every n");
    std::vector<unsigned char> buf(spmhd::PackedIds::Bytes((PetscInt)ids.size()));
    const PetscInt used = spmhd::PackedIds::Pack(ids.data(), (PetscInt)ids.size(), prev, buf.data()) - buf.data();
    const PetscInt expect = ((PetscInt)ids.size() + 3) / 4 + zbytes;
    Check(used == expect, "packing: " + std::to_string(used) + " bytes, as the lengths say (" + std::to_string(expect) + ")");
  }
  const int rc = unit_check::Report("neighbours");
  PetscFinalize();
  return rc;
}
