// MHD rotor (Balsara & Spicer 1999, J. Comput. Phys. 149, 270): periodic [-0.5,0.5]^2, gamma 1.4,
// P 1, B = (5/sqrt(4 pi), 0, 0); a disc r < r0 = 0.1 of rho 10 spinning rigidly at v0 = 2 at its
// edge (angular velocity v0/r0), rho 1 at rest outside, the velocity tapered linearly to 0 between
// r0 and r1 = 0.115; t = 0.15. Equal-mass particles: the disc is cut from a lattice sqrt(10) finer
// than the outer one, which is cut at the same radius, so the two do not overlap.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode SetupMHDRotor(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 128;
  PetscOptionsBegin(sc->comm, sc->prefix, "MHD rotor setup (-setup mhd_rotor)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x and y in the outer (rho 1) lattice", "", nx, &nx, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 1.4, 0.15, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  PetscCheck(sc->par->dim == 2, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup mhd_rotor needs -dim 2");
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal rho_in = 10, rho_out = 1, P = 1, v0 = 2, r0 = 0.1, r1 = 0.115;
  const PetscReal B[3] = {5.0 / std::sqrt(4 * PETSC_PI), 0, 0};
  const PetscReal dxo = 1.0 / (PetscReal)nx, dxi = dxo * std::sqrt(rho_out / rho_in);
  const PetscReal m = rho_out * dxo * dxo;  // = rho_in dxi^2
  // Global list in id order: the disc (fine lattice centred on the origin), then the outer lattice.
  std::vector<PetscReal> x;
  const PetscInt ni = (PetscInt)std::ceil(r0 / dxi);
  PetscCall(SetupGuard(sc, "-nx", CountSum(CountProduct({2 * (PetscInt64)ni, 2 * (PetscInt64)ni}), CountProduct({nx, nx}))));
  for (PetscInt j = -ni; j < ni; ++j)
    for (PetscInt i = -ni; i < ni; ++i) {
      const PetscReal xp[3] = {(i + 0.5) * dxi, (j + 0.5) * dxi, 0};
      if (std::hypot(xp[0], xp[1]) < r0) x.insert(x.end(), xp, xp + 3);
    }
  const PetscInt64 Nin = (PetscInt64)(x.size() / 3);
  std::vector<PetscReal> xo;
  const PetscInt n[3] = {nx, nx, 1};
  const PetscReal lo[3] = {-0.5, -0.5, 0}, hi[3] = {0.5, 0.5, 1};
  PetscCall(LatticePoints(sc, 2, n, lo, hi, PETSC_FALSE, &xo));
  for (size_t p = 0; p < xo.size(); p += 3)
    if (std::hypot(xo[p], xo[p + 1]) >= r0) x.insert(x.end(), &xo[p], &xo[p] + 3);
  const PetscInt64 N = (PetscInt64)(x.size() / 3);
  PetscInt64 b, e;
  EvenSplit(sc->comm, N, &b, &e);
  for (PetscInt64 p = b; p < e; ++p) {
    const PetscReal *xp = &x[3 * p];
    const PetscReal r = std::hypot(xp[0], xp[1]), rho = p < Nin ? rho_in : rho_out;
    // Rigid rotation inside r0; outside, the edge speed v0 tapered linearly to 0 at r1.
    const PetscReal vphi_over_r = r < r0 ? v0 / r0 : (r < r1 ? v0 * (r1 - r) / ((r1 - r0) * r) : 0.0);
    const PetscReal v[3] = {-vphi_over_r * xp[1], vphi_over_r * xp[0], 0};
    ic.Push(xp, v, P / ((gamma - 1) * rho), m, sc->par->hfact * std::sqrt(m / rho), 0, B);
  }
  ic.id_offset = b;
  ic.dom.dim = 2;
  ic.dom.lo = {-0.5, -0.5, 0};
  ic.dom.hi = {0.5, 0.5, 1};
  ic.dom.periodic = {PETSC_TRUE, PETSC_TRUE, PETSC_TRUE};
  ic.grid_lo = ic.dom.lo;
  ic.grid_hi = ic.dom.hi;
  PetscFunctionReturn(0);
}

}  // namespace spmhd
