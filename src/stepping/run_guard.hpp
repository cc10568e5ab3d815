// What stops a run early and keeps its results: the state guard (after every step, a non-finite
// or non-positive rho, h, u or m, or a non-finite state slot, in any particle ends the run with a
// message naming the particle id, the quantity, the step and the time, and the state goes to a
// crash file), SIGTERM/SIGINT (the run ends after the current step with a restart snapshot) and
// -max_walltime. The same particle check validates the rows of a restart file.
#pragma once
#include <petscsys.h>

#include <csignal>
#include <string>

#include "core/model.hpp"
#include "particles/check.hpp"
#include "sph/local.hpp"

namespace spmhd {

class RunGuard {
 public:
  explicit RunGuard(Model &m) : m_(m) {}
  RunGuard(const RunGuard &) = delete;
  RunGuard &operator=(const RunGuard &) = delete;
  ~RunGuard();  // the signal handlers the run replaced come back

  // SIGTERM and SIGINT set a flag for the rest of the run (a second one ends the process at once).
  PetscErrorCode Install();
  // After a step: one pass over the owned particles (rho of the step's last density pass lp where
  // it covers them) and one allreduce that also carries a caught signal and the -max_walltime
  // limit. *bad: the state failed (Bad() says where); *stop: end after this step.
  PetscErrorCode Check(const LocalParticles &lp, PetscBool *bad, PetscBool *stop);
  const BadParticle &Bad() const { return bad_; }
  int Signal() const { return signal_; }         // the signal that asked to stop (0: none)
  bool WallTimeReached() const { return wall_; }

 private:
  Model &m_;
  BadParticle bad_;
  int signal_ = 0;
  bool wall_ = false;
  bool installed_ = false;
  struct sigaction old_term_{}, old_int_{};
};

}  // namespace spmhd
