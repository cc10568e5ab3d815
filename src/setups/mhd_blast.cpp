// MHD blast wave (Londrillo & Del Zanna 2000, ApJ 530, 508; Stone et al. 2008, ApJS 178, 137):
// periodic [-0.5,0.5]^2 (-dim 3: [-0.5,0.5]^3, a sphere), rho 1, P 10 inside r < 0.1 and 0.1
// outside (a sharp jump on a uniform cubic lattice), v 0, B = (1, 1, 0)/sqrt(2), gamma 5/3, t = 0.2.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode SetupMHDBlast(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 128;
  PetscOptionsBegin(sc->comm, sc->prefix, "MHD blast wave setup (-setup mhd_blast)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along each axis", "", nx, &nx, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 0.2, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  const PetscInt dim = sc->par->dim;
  PetscCheck(dim == 2 || dim == 3, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup mhd_blast needs -dim 2 or 3 (got %" PetscInt_FMT ")", dim);
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal B0 = 1.0 / std::sqrt(2.0);
  const PetscInt n[3] = {nx, nx, dim == 3 ? nx : 1};
  const PetscReal lo[3] = {-0.5, -0.5, dim == 3 ? -0.5 : 0}, hi[3] = {0.5, 0.5, dim == 3 ? 0.5 : 1};
  PetscCall(PeriodicBoxBuild(sc, n, lo, hi, 1.0, gamma, [=](const PetscReal x[3], PetscReal *, PetscReal *P, PetscReal B[3]) {
    const PetscReal r2 = x[0] * x[0] + x[1] * x[1] + (dim == 3 ? x[2] * x[2] : 0.0);
    *P = r2 < 0.01 ? 10.0 : 0.1;
    B[0] = B0;
    B[1] = B0;
  }));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
