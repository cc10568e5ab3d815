// Sod (1978) shock tube: rho 1 | 0.125, P 1 | 0.1, v 0, gamma 1.4, interface at x = 0, t = 0.2,
// equal-mass particles (left spacing 1/8 of the right in 1D, 1/2 in 3D), fixed boundary particles
// beyond x = -0.5 and x = 0.5. In 3D (-dim 3) a slab periodic in y and z. ShockTubeBuild, the
// particle builder, is shared with the MHD shock tubes (mhd_shock_tubes.cpp).
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode ShockTubeBuild(SetupContext *sc, const char *setup, PetscInt nx, PetscInt ny, const TubeState &L,
                              const TubeState &R, PetscReal gamma, PetscBool mhd) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  const int dim = (int)sc->par->dim;
  PetscCheck(dim == 1 || dim == 3, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup %s supports -dim 1 and -dim 3 (got %d)", setup, dim);
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  PetscCheck(dim == 1 || (ny > 0 && ny % 2 == 0), sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-ny must be positive and even (got %" PetscInt_FMT ")", ny);
  const PetscReal dxL = 0.5 / (PetscReal)nx;
  // Equal masses: right spacing (rhoL/rhoR)^(1/dim) times the left one.
  const PetscReal ratio = std::pow(L.rho / R.rho, 1.0 / dim);
  const PetscInt nxR = std::max<PetscInt>(1, (PetscInt)std::lround(0.5 / (dxL * ratio)));
  const PetscReal dxR = 0.5 / (PetscReal)nxR;
  const PetscReal Ly = dim == 3 ? ny * dxL : 1.0;
  const PetscInt nyR = dim == 3 ? std::max<PetscInt>(1, (PetscInt)std::lround(Ly / dxR)) : 1;
  const PetscReal Rk = kernels::Radius(sc->par->kernel), hf = sc->par->hfact;
  // Boundary layers: two kernel supports deep, so every boundary particle a fluid particle sees has a full neighbourhood.
  const PetscInt nbL = (PetscInt)std::ceil(2 * Rk * hf) + 1, nbR = nbL;
  const PetscReal mL = L.rho * dxL * (dim == 3 ? dxL * dxL : 1.0);
  const PetscReal mR = R.rho * dxR * (dim == 3 ? (Ly / nyR) * (Ly / nyR) : 1.0);
  struct Block { PetscReal x0; PetscInt nx; PetscReal dx; PetscInt ny; const TubeState *s; PetscReal m; PetscInt flag; };
  const Block blocks[4] = {{-0.5 - nbL * dxL, nbL, dxL, dim == 3 ? ny : 1, &L, mL, 1},
                           {-0.5, nx, dxL, dim == 3 ? ny : 1, &L, mL, 0},
                           {0.0, nxR, dxR, nyR, &R, mR, 0},
                           {0.5, nbR, dxR, nyR, &R, mR, 1}};
  // Every rank walks the blocks in global id order and keeps its even share.
  PetscInt64 N = 0;
  for (const Block &bk : blocks) N = CountSum(N, CountProduct({bk.nx, bk.ny, bk.ny}));
  PetscCall(SetupGuard(sc, dim == 1 ? "-nx" : "-nx, -ny", N));
  PetscInt64 b, e, id = 0;
  EvenSplit(sc->comm, N, &b, &e);
  for (const Block &bk : blocks) {
    const TubeState &s = *bk.s;
    const PetscReal dy = dim == 3 ? Ly / bk.ny : 0;
    const PetscReal h = hf * std::pow(bk.m / s.rho, 1.0 / dim), u = s.P / ((gamma - 1) * s.rho);
    for (PetscInt k = 0; k < bk.ny; ++k)
      for (PetscInt j = 0; j < bk.ny; ++j)
        for (PetscInt i = 0; i < bk.nx; ++i, ++id) {
          if (id < b || id >= e) continue;
          const PetscReal x[3] = {bk.x0 + (i + 0.5) * bk.dx, dim == 3 ? (j + 0.5) * dy : 0, dim == 3 ? (k + 0.5) * dy : 0};
          if (mhd) ic.Push(x, s.v, u, bk.m, h, bk.flag, s.B);
          else ic.Push(x, s.v, u, bk.m, h, bk.flag);
        }
  }
  ic.id_offset = b;
  ic.dom.dim = dim;
  ic.dom.lo = {-0.5, 0, 0};
  ic.dom.hi = {0.5, Ly, Ly};
  ic.dom.periodic = {PETSC_FALSE, PETSC_TRUE, PETSC_TRUE};
  ic.grid_lo = {-0.5 - nbL * dxL, 0, 0};
  ic.grid_hi = {0.5 + nbR * dxR, Ly, Ly};
  PetscFunctionReturn(0);
}

PetscErrorCode SetupSod(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 400, ny = 8;
  PetscReal rhoL = 1, rhoR = 0.125, PL = 1, PR = 0.1;
  PetscOptionsBegin(sc->comm, sc->prefix, "Sod shock tube setup (-setup sod)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x in the left half", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsInt("-ny", "Particles along y and z in the left state (3D; even)", "", ny, &ny, nullptr));
  PetscCall(PetscOptionsReal("-sod_rho_left", "Left density", "", rhoL, &rhoL, nullptr));
  PetscCall(PetscOptionsReal("-sod_rho_right", "Right density", "", rhoR, &rhoR, nullptr));
  PetscCall(PetscOptionsReal("-sod_P_left", "Left pressure", "", PL, &PL, nullptr));
  PetscCall(PetscOptionsReal("-sod_P_right", "Right pressure", "", PR, &PR, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 1.4, 0.2, PETSC_FALSE, 1)) PetscFunctionReturn(0);
  PetscCheck(rhoL > 0 && rhoR > 0 && PL > 0 && PR > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "Sod states must have positive density and pressure");
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const TubeState L = {rhoL, PL, {0, 0, 0}, {0, 0, 0}}, R = {rhoR, PR, {0, 0, 0}, {0, 0, 0}};
  PetscCall(ShockTubeBuild(sc, "sod", nx, ny, L, R, gamma, PETSC_FALSE));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
