#include "stepping/run_guard.hpp"

#include <petsctime.h>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace spmhd {

namespace {
volatile std::sig_atomic_t g_signal = 0;  // the first SIGTERM/SIGINT caught during Run

extern "C" void OnStopSignal(int sig) {
  if (g_signal) {  // a second signal: end now, the way the signal does by default
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal = sig;
}

}  // namespace

RunGuard::~RunGuard() {
  if (!installed_) return;
  sigaction(SIGTERM, &old_term_, nullptr);
  sigaction(SIGINT, &old_int_, nullptr);
  g_signal = 0;
}

PetscErrorCode RunGuard::Install() {
  PetscFunctionBegin;
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  g_signal = 0;
  PetscCheck(sigaction(SIGTERM, &sa, &old_term_) == 0 && sigaction(SIGINT, &sa, &old_int_) == 0, m_.comm, PETSC_ERR_SYS,
             "cannot install the SIGTERM/SIGINT handlers");
  installed_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode RunGuard::Check(const LocalParticles &lp, PetscBool *bad, PetscBool *stop) {
  PetscFunctionBegin;
  PetscInt n;
  PetscCall(m_.store.LocalSize(&n));
  SwarmField<PetscReal> st, aux, mass;
  SwarmField<PetscInt64> gid;
  PetscCall(st.Get(m_.store.swarm, fields::kState));
  PetscCall(aux.Get(m_.store.swarm, fields::kAux));
  PetscCall(mass.Get(m_.store.swarm, fields::kMass));
  PetscCall(gid.Get(m_.store.swarm, fields::kGid));
  const PetscReal *rho = lp.nown == n && (PetscInt)lp.q.size() >= n * kNq ? &lp.q[qRho] : nullptr;
  FindBadParticle(m_.lay, n, st.data(), aux.data(), mass.data(), rho, kNq, gid.data(), 0, &bad_);
  PetscCall(gid.Restore());
  PetscCall(mass.Restore());
  PetscCall(aux.Restore());
  PetscCall(st.Restore());
  PetscInt64 wall = 0;
  if (m_.ctl.max_walltime > 0) {
    PetscLogDouble now;
    PetscCall(PetscTime(&now));
    wall = now - m_.ctl.wall_start >= m_.ctl.max_walltime ? 1 : 0;
  }
  // One allreduce: the lowest failing id, the largest signal number caught and the wall-time flag.
  PetscInt64 loc[3] = {bad_.gid, -(PetscInt64)g_signal, -wall}, glob[3];
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPIU_INT64, MPI_MIN, m_.comm));
  *bad = glob[0] != kNoParticle ? PETSC_TRUE : PETSC_FALSE;
  if (*bad) PetscCall(ShareBadParticle(m_.comm, glob[0], &bad_));
  signal_ = (int)-glob[1];
  wall_ = glob[2] != 0;
  *stop = signal_ || wall_ ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(0);
}

}  // namespace spmhd
