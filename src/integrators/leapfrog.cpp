#include "integrators/leapfrog.hpp"

#include <petsc/private/tsimpl.h>

#include <vector>

#include "core/guards.hpp"
#include "core/tight.hpp"

namespace spmhd {

namespace {

struct TSLeapfrog {
  PetscInt nvar = 0, ix = 0, iv = 3, dim = 3;  // dim: the drifted position axes (inactive axes stay put)
  Vec rate = nullptr;  // F_n, not owned
  // y_{n+1/2} of the components that are kicked (all but the positions): nvar - 3 per particle,
  // not a whole state Vec.
  std::vector<PetscScalar> half;
};

PetscErrorCode TSReset_Leapfrog(TS ts) {
  PetscFunctionBegin;
  auto *lf = (TSLeapfrog *)ts->data;
  std::vector<PetscScalar>().swap(lf->half);
  PetscFunctionReturn(0);
}

PetscErrorCode TSDestroy_Leapfrog(TS ts) {
  PetscFunctionBegin;
  PetscCall(TSReset_Leapfrog(ts));
  delete (TSLeapfrog *)ts->data;
  ts->data = nullptr;
  PetscCall(PetscObjectComposeFunction((PetscObject)ts, "TSLeapfrogSetLayout_C", nullptr));
  PetscCall(PetscObjectComposeFunction((PetscObject)ts, "TSLeapfrogSetRate_C", nullptr));
  PetscFunctionReturn(0);
}

PetscErrorCode TSSetUp_Leapfrog(TS ts) {
  PetscFunctionBegin;
  auto *lf = (TSLeapfrog *)ts->data;
  PetscCheck(lf->nvar > 0, PetscObjectComm((PetscObject)ts), PETSC_ERR_ORDER, "TSLeapfrogSetLayout() must be called first");
  PetscFunctionReturn(0);
}

PetscErrorCode TSStep_Leapfrog(TS ts) {
  PetscFunctionBegin;
  auto *lf = (TSLeapfrog *)ts->data;
  PetscCheck(lf->rate, PetscObjectComm((PetscObject)ts), PETSC_ERR_ORDER, "TSLeapfrogSetRate() must be called before TSStep()");
  const PetscReal dt = ts->time_step, t = ts->ptime;
  PetscInt n;
  PetscCall(VecGetLocalSize(ts->vec_sol, &n));
  const PetscInt np = n / lf->nvar, nv = lf->nvar, ix = lf->ix, iv = lf->iv, dim = lf->dim, nk = nv - 3;
  // slot of state component k among the kicked ones (the positions ix..ix+2 are skipped)
  auto kslot = [ix](PetscInt k) { return k < ix ? k : k - 3; };
  ResizeTight(lf->half, (size_t)(np * nk));
  VecArray ya, Fa;
  PetscCall(TSPreStage(ts, t));
  PetscCall(ya.Get(ts->vec_sol));
  PetscCall(Fa.Get(lf->rate));
  PetscScalar *y = ya.data(), *F = Fa.data();
  for (PetscInt p = 0; p < np; ++p) {
    PetscScalar *s = y + p * nv, *h = lf->half.data() + p * nk;
    const PetscScalar *f = F + p * nv;
    for (PetscInt k = 0; k < nv; ++k)
      if (k < ix || k >= ix + 3) h[kslot(k)] = s[k] + 0.5 * dt * f[k];             // kick
    for (PetscInt d = 0; d < 3; ++d) s[ix + d] = s[ix + d] + (d < dim ? dt * h[kslot(iv + d)] : 0);  // drift
    for (PetscInt k = 0; k < nv; ++k)
      if (k < ix || k >= ix + 3) s[k] = h[kslot(k)] + 0.5 * dt * f[k];             // predictor
  }
  PetscCall(Fa.Restore());
  PetscCall(ya.Restore());
  PetscCall(TSComputeRHSFunction(ts, t + dt, ts->vec_sol, lf->rate));
  PetscCall(ya.Get(ts->vec_sol));
  PetscCall(Fa.Get(lf->rate));
  y = ya.data();
  F = Fa.data();
  for (PetscInt p = 0; p < np; ++p) {
    PetscScalar *s = y + p * nv;
    const PetscScalar *h = lf->half.data() + p * nk, *f = F + p * nv;
    for (PetscInt k = 0; k < nv; ++k)
      if (k < ix || k >= ix + 3) s[k] = h[kslot(k)] + 0.5 * dt * f[k];             // kick
  }
  PetscCall(Fa.Restore());
  PetscCall(ya.Restore());
  PetscCall(TSPostStage(ts, t, 0, &ts->vec_sol));
  ts->ptime += dt;
  PetscFunctionReturn(0);
}

PetscErrorCode TSView_Leapfrog(TS ts, PetscViewer viewer) {
  PetscFunctionBegin;
  PetscBool iascii;
  PetscCall(PetscObjectTypeCompare((PetscObject)viewer, PETSCVIEWERASCII, &iascii));
  if (iascii) PetscCall(PetscViewerASCIIPrintf(viewer, "  Kick-drift-kick leapfrog, one RHS evaluation per step\n"));
  PetscFunctionReturn(0);
}

PetscErrorCode SetLayout_Leapfrog(TS ts, PetscInt nvar, PetscInt ix, PetscInt iv, PetscInt dim) {
  PetscFunctionBegin;
  auto *lf = (TSLeapfrog *)ts->data;
  lf->nvar = nvar;
  lf->ix = ix;
  lf->iv = iv;
  lf->dim = dim;
  PetscFunctionReturn(0);
}

PetscErrorCode SetRate_Leapfrog(TS ts, Vec rate) {
  PetscFunctionBegin;
  ((TSLeapfrog *)ts->data)->rate = rate;
  PetscFunctionReturn(0);
}

PetscErrorCode TSCreate_Leapfrog(TS ts) {
  PetscFunctionBegin;
  ts->ops->reset = TSReset_Leapfrog;
  ts->ops->destroy = TSDestroy_Leapfrog;
  ts->ops->setup = TSSetUp_Leapfrog;
  ts->ops->step = TSStep_Leapfrog;
  ts->ops->view = TSView_Leapfrog;
  ts->usessnes = PETSC_FALSE;
  ts->data = new TSLeapfrog();
  PetscCall(PetscObjectComposeFunction((PetscObject)ts, "TSLeapfrogSetLayout_C", SetLayout_Leapfrog));
  PetscCall(PetscObjectComposeFunction((PetscObject)ts, "TSLeapfrogSetRate_C", SetRate_Leapfrog));
  PetscFunctionReturn(0);
}

}  // namespace

PetscErrorCode TSLeapfrogRegister() {
  static bool done = false;
  PetscFunctionBegin;
  if (!done) PetscCall(TSRegister(TSLEAPFROG, TSCreate_Leapfrog));
  done = true;
  PetscFunctionReturn(0);
}

PetscErrorCode TSLeapfrogSetLayout(TS ts, PetscInt nvar, PetscInt ix, PetscInt iv, PetscInt dim) {
  PetscFunctionBegin;
  PetscTryMethod(ts, "TSLeapfrogSetLayout_C", (TS, PetscInt, PetscInt, PetscInt, PetscInt), (ts, nvar, ix, iv, dim));
  PetscFunctionReturn(0);
}

PetscErrorCode TSLeapfrogSetRate(TS ts, Vec rate) {
  PetscFunctionBegin;
  PetscTryMethod(ts, "TSLeapfrogSetRate_C", (TS, Vec), (ts, rate));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
