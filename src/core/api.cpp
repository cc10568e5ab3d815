// The public API (include/spmhd/spmhd.hpp) over spmhd::Sim.
#include "spmhd/spmhd.hpp"

#include <memory>
#include <new>

#include "core/options_check.hpp"
#include "core/sim.hpp"
#include "setups/setups.hpp"

struct _p_Spmhd {
  explicit _p_Spmhd(MPI_Comm c) : sim(c) {}
  spmhd::Sim sim;
  SpmhdExternalRates ext = nullptr;
  void *ext_ctx = nullptr;
};

namespace {
SpmhdStateLayout PublicLayout(const spmhd::StateLayout &l) { return {l.nvar, l.ix, l.iv, l.iu, l.ialpha, l.iB, l.ipsi, l.iA, l.iphi, l.iealpha, l.iebeta}; }

PetscErrorCode ExtAdapter(void *ctx, PetscReal t, PetscInt n, const spmhd::StateLayout &lay, const PetscReal *state,
                          const PetscReal *mass, PetscReal *rates) {
  PetscFunctionBegin;
  auto *s = (_p_Spmhd *)ctx;
  const SpmhdStateLayout pl = PublicLayout(lay);
  PetscCall(s->ext(s->ext_ctx, t, n, &pl, state, mass, rates));
  PetscFunctionReturn(0);
}
}  // namespace

PetscErrorCode SpmhdCreate(MPI_Comm comm, Spmhd *s) {
  PetscFunctionBegin;
  *s = new (std::nothrow) _p_Spmhd(comm);
  PetscCheck(*s, comm, PETSC_ERR_MEM, "cannot allocate the spmhd module");
  PetscFunctionReturn(0);
}
PetscErrorCode SpmhdSetOptionsPrefix(Spmhd s, const char prefix[]) {
  s->sim.SetOptionsPrefix(prefix);
  return 0;
}
PetscErrorCode SpmhdSetParticles(Spmhd s, const SpmhdParticles *p) {
  PetscFunctionBegin;
  MPI_Comm comm = s->sim.Comm();
  PetscCheck(!s->sim.Ts(), comm, PETSC_ERR_ORDER, "SpmhdSetParticles() must come before SpmhdSetFromOptions()");
  PetscCheck(p && p->n >= 0, comm, PETSC_ERR_ARG_WRONG, "SpmhdSetParticles: no particle description, or n < 0");
  PetscCheck(p->n == 0 || (p->x && p->v && p->m && p->u && p->h), comm, PETSC_ERR_ARG_NULL, "SpmhdSetParticles: x, v, m, u and h are required");
  auto e = std::make_shared<spmhd::ExternalParticles>();
  const size_t n = (size_t)p->n;
  e->source = "SpmhdSetParticles";
  e->dim = p->dim;
  for (int d = 0; d < 3; ++d) {
    e->lo[d] = p->lo[d];
    e->hi[d] = p->hi[d];
  }
  e->has_id = p->id ? PETSC_TRUE : PETSC_FALSE;
  e->has_B = p->B ? PETSC_TRUE : PETSC_FALSE;
  e->has_A = p->A ? PETSC_TRUE : PETSC_FALSE;
  if (n > 0) {
    e->x.assign(p->x, p->x + 3 * n);
    e->v.assign(p->v, p->v + 3 * n);
    e->m.assign(p->m, p->m + n);
    e->u.assign(p->u, p->u + n);
    e->h.assign(p->h, p->h + n);
    if (p->id) e->id.assign(p->id, p->id + n);
    if (p->B) e->B.assign(p->B, p->B + 3 * n);
    if (p->A) e->A.assign(p->A, p->A + 3 * n);
  }
  s->sim.SetExternalParticles(std::move(e));
  PetscFunctionReturn(0);
}
PetscErrorCode SpmhdSetFromOptions(Spmhd s) { return s->sim.SetFromOptions(); }
PetscErrorCode SpmhdSetUp(Spmhd s) { return s->sim.SetUp(); }
PetscErrorCode SpmhdRun(Spmhd s) { return s->sim.Run(); }
PetscErrorCode SpmhdCheckUnusedOptions(Spmhd s) { return spmhd::CheckUnusedOptions(s->sim.Comm(), s->sim.Prefix()); }
PetscErrorCode SpmhdGetSwarm(Spmhd s, DM *swarm) {
  *swarm = s->sim.Store().swarm;
  return 0;
}
PetscErrorCode SpmhdGetTS(Spmhd s, TS *ts) {
  *ts = s->sim.Ts();
  return 0;
}
PetscErrorCode SpmhdGetStateLayout(Spmhd s, SpmhdStateLayout *lay) {
  *lay = PublicLayout(s->sim.Layout());
  return 0;
}
PetscErrorCode SpmhdCreateStateVec(Spmhd s, Vec *U) { return s->sim.CreateStateVec(U); }
PetscErrorCode SpmhdDestroyStateVec(Spmhd s, Vec *U) { return s->sim.DestroyStateVec(U); }
PetscErrorCode SpmhdComputeRHS(Spmhd s, PetscReal t, Vec U, Vec F) { return s->sim.ComputeRHSFresh(t, U, F); }
PetscErrorCode SpmhdSetExternalRates(Spmhd s, SpmhdExternalRates f, void *ctx) {
  s->ext = f;
  s->ext_ctx = ctx;
  s->sim.SetExternalForce(f ? ExtAdapter : nullptr, s);
  return 0;
}
PetscErrorCode SpmhdSetResistivity(Spmhd s, SpmhdResistivity f, void *ctx) { return s->sim.SetEtaFunction(f, ctx); }
PetscErrorCode SpmhdSetUpTS(Spmhd s, TS ts) { return s->sim.SetUpTS(ts); }
PetscErrorCode SpmhdStep(Spmhd s, PetscReal dt) {
  PetscFunctionBegin;
  PetscCall(s->sim.Start());
  PetscCall(s->sim.Advance(dt > 0 ? dt : s->sim.TimeStep()));
  PetscFunctionReturn(0);
}
PetscErrorCode SpmhdGetTimeStep(Spmhd s, PetscReal *dt) {
  PetscFunctionBegin;
  PetscCall(s->sim.Start());
  *dt = s->sim.TimeStep();
  PetscFunctionReturn(0);
}
PetscErrorCode SpmhdGetStepInfo(Spmhd s, PetscInt *steps, PetscInt64 *rhs, PetscReal *time) {
  if (steps) *steps = s->sim.Step();
  if (rhs) *rhs = s->sim.RhsEvaluations();
  if (time) *time = s->sim.Time();
  return 0;
}
PetscErrorCode SpmhdWriteSnapshot(Spmhd s, const char path[]) {
  PetscFunctionBegin;
  PetscCheck(s->sim.Store().swarm, s->sim.Comm(), PETSC_ERR_ORDER, "SpmhdWriteSnapshot() needs SpmhdSetUp() first");
  PetscCall(s->sim.WriteSnapshot(path));
  PetscFunctionReturn(0);
}
PetscErrorCode SpmhdGetStopSignal(Spmhd s, int *signum) {
  *signum = s->sim.StopSignal();
  return 0;
}
PetscErrorCode SpmhdDestroy(Spmhd *s) {
  delete *s;
  *s = nullptr;
  return 0;
}
