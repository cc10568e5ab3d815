// What every unit of one module instance reads: the options prefix, the run parameters, the
// packed-state layout, the domain and DMDA box, run control and the particles themselves.
// Owned by Sim; the RHS pipeline, the stepper, the resistive integration and the output hold a
// reference to it.
#pragma once
#include <petsclog.h>
#include <petscvec.h>

#include <array>
#include <string>

#include "core/context.hpp"
#include "particles/store.hpp"

namespace spmhd {

// Output and run control (-t_final, -output_dir, -output_dt, -diag_every, -progress_every, ...).
struct RunControl {
  PetscReal t_final = 0.2;
  PetscReal output_dt = 0;
  PetscInt max_steps = 100000000;
  PetscReal max_memory = 0;  // -max_memory GiB (0: the memory available)
  PetscInt diag_every = 1;
  PetscReal migrate_margin = 0;  // > 0: migrate only when a particle is this fraction of a DMDA cell outside its rank's block
  PetscBool diag_fresh = PETSC_FALSE;  // rows from a density pass at the state itself, not from the last pass
  PetscInt progress_every = 20;
  PetscBool quiet = PETSC_FALSE;
  std::string output_dir = "out";
  std::string restart_file;
  std::string integrator = "ts";
  PetscReal fit_growth_from = -1;  // -fit_growth_from T: fit ln E_mag vs t for t >= T at the end (< 0: off)
  PetscReal max_walltime = 0;      // -max_walltime S: end with a restart snapshot after the step that passes S seconds (0: off)
  PetscLogDouble wall_start = 0;   // wall clock when the options were read (the -max_walltime origin)
};

struct Model {
  explicit Model(MPI_Comm c) : comm(c) {}
  Model(const Model &) = delete;
  Model &operator=(const Model &) = delete;
  MPI_Comm comm;
  std::string prefix;  // options prefix of every option the module reads
  Params par;
  StateLayout lay;
  Domain dom;
  std::array<PetscReal, 3> grid_lo{}, grid_hi{};  // DMDA box (domain + boundary layers)
  PetscReal cell_min = 0;                         // smallest DMDA cell (>= neighbour-search reach)
  RunControl ctl;
  std::string setup = "kelvin_helmholtz";
  std::string options_string;  // the full options database, for the snapshots
  ParticleStore store;
  const char *Prefix() const { return prefix.empty() ? nullptr : prefix.c_str(); }
  // Zero-copy view of the swarm field "state" (the integrated variables).
  PetscErrorCode CreateStateVec(Vec *U) {
    PetscFunctionBegin;
    PetscCall(DMSwarmCreateGlobalVectorFromField(store.swarm, fields::kState, U));
    PetscFunctionReturn(0);
  }
  PetscErrorCode DestroyStateVec(Vec *U) {
    PetscFunctionBegin;
    PetscCall(DMSwarmDestroyGlobalVectorFromField(store.swarm, fields::kState, U));
    PetscFunctionReturn(0);
  }
};

}  // namespace spmhd
