// Orszag-Tang vortex (Orszag & Tang 1979, J. Fluid Mech. 90, 129; as in Price 2012, J. Comput.
// Phys. 231, 759, and Stone et al. 2008, ApJS 178, 137): periodic [0,1]^2, gamma 5/3,
// rho 25/(36 pi), P 5/(12 pi), v = (-sin 2 pi y, sin 2 pi x, 0), B = B0 (-sin 2 pi y, sin 4 pi x, 0)
// with B0 = 1/sqrt(4 pi), t = 0.5. 2D: uniform square lattice of nx^2 particles. 3D: a slab of -nz
// particle layers periodic in z, by default on the face-centred cubic (close-packed) lattice as
// Phantom's orstang set-up: nearest-neighbour distance about 1/nx (cells of side 1/round(nx/sqrt 2)),
// two layers per cell, so -nx 48 -nz 28 gives 64 736 particles in 1 x 1 x 0.41, as Phantom's 48 x 56
// x 24 in 1 x 1 x 0.41; -ot_close_packed 0 takes the cubic lattice (layers at 1/nx, slab nz/nx thick).
// Potentials: A_z = B0 (cos(2 pi y)/(2 pi) + cos(4 pi x)/(4 pi)),
// Euler potentials alpha = A_z, beta = z.
#include <algorithm>
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode SetupOrszagTang(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 128, nz = 6;
  PetscBool close_packed = PETSC_TRUE, cp_set = PETSC_FALSE;
  PetscOptionsBegin(sc->comm, sc->prefix, "Orszag-Tang vortex setup (-setup orszag_tang)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x and y", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsInt("-nz", "Particle layers along z (3D slab)", "", nz, &nz, nullptr));
  PetscCall(PetscOptionsBool("-ot_close_packed", "3D: face-centred cubic (close-packed) lattice; 0: the cubic one", "", close_packed,
                             &close_packed, &cp_set));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 0.5, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  const int dim = (int)sc->par->dim;
  PetscCheck(dim == 2 || dim == 3, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup orszag_tang supports -dim 2 and -dim 3 (got %d)", dim);
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  PetscCheck(dim == 2 || nz > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nz must be positive (got %" PetscInt_FMT ")", nz);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal rho = 25.0 / (36.0 * PETSC_PI), P = 5.0 / (12.0 * PETSC_PI), B0 = 1.0 / std::sqrt(4 * PETSC_PI);
  PetscCheck(!(cp_set && close_packed) || dim == 3, sc->comm, PETSC_ERR_ARG_INCOMP, "-ot_close_packed needs -dim 3 (got %d)", dim);
  if (dim != 3) close_packed = PETSC_FALSE;
  // Lattice cells per axis: the cubic lattice has one particle and one layer per cell, the
  // face-centred cubic one four particles and two layers per cell.
  const PetscInt ncell = close_packed ? std::max<PetscInt>(1, (PetscInt)std::lround(nx / std::sqrt(2.0))) : nx;
  const PetscInt n[3] = {ncell, ncell, close_packed ? std::max<PetscInt>(1, (nz + 1) / 2) : nz};
  const PetscReal hz = n[2] / (PetscReal)ncell;
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {1, 1, hz};
  auto Az = [=](const PetscReal x[3]) {
    return B0 * (std::cos(2 * PETSC_PI * x[1]) / (2 * PETSC_PI) + std::cos(4 * PETSC_PI * x[0]) / (4 * PETSC_PI));
  };
  BoxPotentials pot;
  pot.A = [=](const PetscReal x[3], PetscReal A[3]) { A[2] = Az(x); };
  pot.euler = [=](const PetscReal x[3], PetscReal *alpha, PetscReal *beta) {
    *alpha = Az(x);
    *beta = 0;
  };
  pot.bg.Gbeta = {0, 0, 1};
  PetscCall(PeriodicBoxBuild(
      sc, n, lo, hi, rho, gamma,
      [=](const PetscReal x[3], PetscReal v[3], PetscReal *p, PetscReal B[3]) {
        v[0] = -std::sin(2 * PETSC_PI * x[1]);
        v[1] = std::sin(2 * PETSC_PI * x[0]);
        B[0] = -B0 * std::sin(2 * PETSC_PI * x[1]);  // B_x = dA_z/dy
        B[1] = B0 * std::sin(4 * PETSC_PI * x[0]);   // B_y = -dA_z/dx
        *p = P;
      },
      &pot, 0, close_packed));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
