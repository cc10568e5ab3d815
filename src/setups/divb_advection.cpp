// div B advection (Tricco & Price 2012, J. Comput. Phys. 231, 7214): a blob of non-zero div B,
// B_x = (r^8/r0^8 - 2 r^4/r0^4 + 1)/sqrt(4 pi) for r < r0 = 1/sqrt(8) (0 outside), B_z = 1/sqrt(4 pi),
// rho 1, P 6, gamma 5/3, advected at v = (1, 1) through the periodic box [-0.5,1.5]^2 from the
// origin; by t = 2 it is back where it started.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode SetupDivBAdvection(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 100;
  PetscOptionsBegin(sc->comm, sc->prefix, "div B advection setup (-setup divb_advection)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x and y", "", nx, &nx, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 2.0, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  PetscCheck(sc->par->dim == 2, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup divb_advection needs -dim 2");
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal s = 1.0 / std::sqrt(4 * PETSC_PI), r0 = 1.0 / std::sqrt(8.0);
  const PetscInt n[3] = {nx, nx, 1};
  const PetscReal lo[3] = {-0.5, -0.5, 0}, hi[3] = {1.5, 1.5, 1};
  PetscCall(PeriodicBoxBuild(sc, n, lo, hi, 1.0, gamma, [=](const PetscReal x[3], PetscReal v[3], PetscReal *P, PetscReal B[3]) {
    const PetscReal q = (x[0] * x[0] + x[1] * x[1]) / (r0 * r0), q2 = q * q;  // q2 = r^4/r0^4
    v[0] = 1;
    v[1] = 1;
    *P = 6;
    B[0] = q < 1 ? (q2 * q2 - 2 * q2 + 1) * s : 0;
    B[2] = s;
  }));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
