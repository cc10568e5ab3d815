// MHD shock tubes on x in [-0.5, 0.5]: Brio & Wu (1988, J. Comput. Phys. 75, 400) and Ryu & Jones
// (1995, ApJ 442, 228) test 2A, built like Sod (equal-mass particles, fixed boundary particles;
// -dim 3 gives a slab periodic in y and z). B in code units with mu_0 = 1 (B/sqrt(4 pi) of RJ95).
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

// Brio-Wu: gamma 2, rho 1 | 0.125, P 1 | 0.1, Bx 0.75, By 1 | -1, v 0, t = 0.1.
PetscErrorCode SetupBrioWu(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 800, ny = 8;
  PetscOptionsBegin(sc->comm, sc->prefix, "Brio-Wu MHD shock tube setup (-setup brio_wu)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x in the left half", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsInt("-ny", "Particles along y and z in the left state (3D; even)", "", ny, &ny, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 2.0, 0.1, PETSC_TRUE, 1)) PetscFunctionReturn(0);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const TubeState L = {1.0, 1.0, {0, 0, 0}, {0.75, 1.0, 0}}, R = {0.125, 0.1, {0, 0, 0}, {0.75, -1.0, 0}};
  PetscCall(ShockTubeBuild(sc, "brio_wu", nx, ny, L, R, gamma, PETSC_TRUE));
  PetscFunctionReturn(0);
}

// Ryu-Jones 2A: gamma 5/3; left rho 1.08, v (1.2, 0.01, 0.5), B (2, 3.6, 2)/sqrt(4 pi), P 0.95;
// right rho 1, v 0, B (2, 4, 2)/sqrt(4 pi), P 1; t = 0.2.
PetscErrorCode SetupRyuJones2A(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 400, ny = 8;
  PetscOptionsBegin(sc->comm, sc->prefix, "Ryu-Jones 2A MHD shock tube setup (-setup ryu_jones_2a)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x in the left half", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsInt("-ny", "Particles along y and z in the left state (3D; even)", "", ny, &ny, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 0.2, PETSC_TRUE, 1)) PetscFunctionReturn(0);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal s = 1.0 / std::sqrt(4 * PETSC_PI);
  const TubeState L = {1.08, 0.95, {1.2, 0.01, 0.5}, {2 * s, 3.6 * s, 2 * s}}, R = {1.0, 1.0, {0, 0, 0}, {2 * s, 4 * s, 2 * s}};
  PetscCall(ShockTubeBuild(sc, "ryu_jones_2a", nx, ny, L, R, gamma, PETSC_TRUE));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
