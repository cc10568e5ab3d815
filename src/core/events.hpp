// -log_view events and stages of every spmhd unit (registered once, by RegisterLogEvents).
#pragma once
#include <petscsys.h>

namespace spmhd {

struct LogEvents {
  PetscLogEvent rhs = 0, halo = 0, neighbours = 0, density = 0, force = 0, migrate = 0, output = 0, resist_assemble = 0, resist_solve = 0;
  // individual time steps: the active set's gathering, a substep's loops over every particle (drift,
  // kicks, bins) and the limiter
  PetscLogEvent active_set = 0, substep = 0, limiter = 0;
  PetscLogStage stage_step = 0, stage_io = 0, stage_resist = 0, stage_neighbours = 0, stage_density = 0, stage_force = 0;
};
extern LogEvents ev;

PetscErrorCode RegisterLogEvents();

}  // namespace spmhd
