#include "particles/check.hpp"

#include <cmath>
#include <cstdio>

namespace spmhd {

namespace {
void Name(BadParticle *b, const char *what, PetscInt comp) {
  if (comp >= 0) std::snprintf(b->what, sizeof(b->what), "%s[%d]", what, (int)comp);
  else std::snprintf(b->what, sizeof(b->what), "%s", what);
}

// Name of state slot k ("x", "v", or the layout's name for it) and its component.
void SlotName(const StateLayout &lay, PetscInt k, BadParticle *b) {
  if (k >= lay.ix && k < lay.ix + 3) return Name(b, "x", k - lay.ix);
  if (k >= lay.iv && k < lay.iv + 3) return Name(b, "v", k - lay.iv);
  const std::string *best = nullptr;
  PetscInt off = -1, next = lay.nvar;
  for (const auto &nm : lay.names)
    if (nm.second <= k && nm.second > off) {
      off = nm.second;
      best = &nm.first;
    }
  for (const auto &nm : lay.names)
    if (nm.second > off && nm.second < next) next = nm.second;
  if (!best) return Name(b, "state", k);
  Name(b, best->c_str(), next - off > 1 ? k - off : -1);
}
}  // namespace

std::string BadParticle::Describe() const {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "particle id %lld: %s = %g (%s)", (long long)gid, what, (double)value,
                std::isfinite(value) ? "not positive" : "not finite");
  return buf;
}

void FindBadParticle(const StateLayout &lay, PetscInt n, const PetscReal *state, const PetscReal *aux, const PetscReal *mass,
                     const PetscReal *rho, PetscInt rho_stride, const PetscInt64 *gid, PetscInt64 row0, BadParticle *bad) {
  *bad = BadParticle();
  const PetscInt nv = lay.nvar;
  for (PetscInt p = 0; p < n; ++p) {
    if (gid[p] >= bad->gid) continue;
    BadParticle b;
    const PetscReal *s = state + p * nv;
    for (PetscInt k = 0; k < nv && !b.Found(); ++k)
      if (!std::isfinite(s[k]) || (k == lay.iu && !(s[k] > 0))) {
        SlotName(lay, k, &b);
        b.value = s[k];
        b.gid = gid[p];
      }
    const PetscReal h = aux[p * lay.naux + aH];
    auto positive = [&](const char *what, PetscReal v) {
      if (b.Found() || (std::isfinite(v) && v > 0)) return;
      Name(&b, what, -1);
      b.value = v;
      b.gid = gid[p];
    };
    positive("h", h);
    positive("m", mass[p]);
    if (rho) positive("rho", rho[p * rho_stride]);
    if (b.Found()) {
      b.row = row0 + p;
      *bad = b;
    }
  }
}

PetscErrorCode ShareBadParticle(MPI_Comm comm, PetscInt64 gid_min, BadParticle *bad) {
  PetscFunctionBegin;
  PetscMPIInt rank, size, owner;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscMPIInt mine = bad->gid == gid_min ? rank : size;
  PetscCallMPI(MPI_Allreduce(&mine, &owner, 1, MPI_INT, MPI_MIN, comm));
  PetscCallMPI(MPI_Bcast(bad, (int)sizeof(BadParticle), MPI_BYTE, owner, comm));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
