// Kelvin-Helmholtz instability of McNally, Lyra & Passy (2012, ApJS 201, 18): periodic [0,1]^2,
// rho 1 (outer) | 2 (inner), v_x +0.5 | -0.5 with exponential ramps of width L = 0.025 at
// y = 0.25, 0.75, P = 2.5, gamma = 5/3, seed v_y = 0.01 sin(4 pi x). A uniform lattice with
// particle masses m = rho(y) dx dy (unequal masses keep the lattice isotropic through the ramps).
// magnetised_kh: the same plus a uniform B_x along the flow of plasma beta 2P/B^2 = -mkh_beta.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

namespace {
// McNally et al. 2012 eq. 1-4: the smoothed profile of a quantity with outer value a1, inner a2.
PetscReal Ramp(PetscReal y, PetscReal a1, PetscReal a2, PetscReal L) {
  const PetscReal am = 0.5 * (a1 - a2);
  if (y < 0.25) return a1 - am * std::exp((y - 0.25) / L);
  if (y < 0.5) return a2 + am * std::exp((0.25 - y) / L);
  if (y < 0.75) return a2 + am * std::exp((y - 0.75) / L);
  return a1 - am * std::exp((0.75 - y) / L);
}

struct KHParams {
  PetscInt nx = 64;
  PetscReal rho1 = 1, rho2 = 2, v1 = 0.5, v2 = -0.5, L = 0.025, P0 = 2.5, amp = 0.01;
};

// The options of both KH setups, read inside the caller's options block.
PetscErrorCode KHOptions(PetscOptionItems *PetscOptionsObject, KHParams *k) {
  PetscFunctionBegin;
  PetscCall(PetscOptionsInt("-nx", "Particles along x and y", "", k->nx, &k->nx, nullptr));
  PetscCall(PetscOptionsReal("-kh_rho1", "Outer density", "", k->rho1, &k->rho1, nullptr));
  PetscCall(PetscOptionsReal("-kh_rho2", "Inner density", "", k->rho2, &k->rho2, nullptr));
  PetscCall(PetscOptionsReal("-kh_v1", "Outer x velocity", "", k->v1, &k->v1, nullptr));
  PetscCall(PetscOptionsReal("-kh_v2", "Inner x velocity", "", k->v2, &k->v2, nullptr));
  PetscCall(PetscOptionsReal("-kh_ramp", "Ramp width L", "", k->L, &k->L, nullptr));
  PetscCall(PetscOptionsReal("-kh_P", "Pressure", "", k->P0, &k->P0, nullptr));
  PetscCall(PetscOptionsReal("-kh_seed", "Amplitude of the v_y seed", "", k->amp, &k->amp, nullptr));
  PetscFunctionReturn(0);
}

// Build phase of both KH setups; with mhd every particle gets B = (Bx, 0, 0).
PetscErrorCode KHBuild(SetupContext *sc, const char *setup, const KHParams &k, PetscBool mhd, PetscReal Bx) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscCheck(sc->par->dim == 2, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup %s needs -dim 2", setup);
  PetscCheck(k.nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", k.nx);
  PetscCheck(k.L > 0 && k.rho1 > 0 && k.rho2 > 0 && k.P0 > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-kh_ramp, -kh_rho1, -kh_rho2, -kh_P must be positive");
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscInt n[3] = {k.nx, k.nx, 1};
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  std::vector<PetscReal> x;
  PetscCall(LatticePoints(sc, 2, n, lo, hi, PETSC_FALSE, &x));
  const PetscInt64 N = (PetscInt64)(x.size() / 3);
  PetscInt64 b, e;
  EvenSplit(sc->comm, N, &b, &e);
  const PetscReal dA = 1.0 / (PetscReal)N;
  const PetscReal B[3] = {Bx, 0, 0};
  for (PetscInt64 p = b; p < e; ++p) {
    const PetscReal *xp = &x[3 * p];
    const PetscReal rho = Ramp(xp[1], k.rho1, k.rho2, k.L);
    const PetscReal v[3] = {Ramp(xp[1], k.v1, k.v2, k.L), k.amp * std::sin(4 * PETSC_PI * xp[0]), 0};
    const PetscReal m = rho * dA;
    if (mhd) ic.Push(xp, v, k.P0 / ((gamma - 1) * rho), m, sc->par->hfact * std::sqrt(m / rho), 0, B);
    else ic.Push(xp, v, k.P0 / ((gamma - 1) * rho), m, sc->par->hfact * std::sqrt(m / rho), 0);
  }
  ic.id_offset = b;
  ic.dom.dim = 2;
  ic.dom.lo = {0, 0, 0};
  ic.dom.hi = {1, 1, 1};
  ic.dom.periodic = {PETSC_TRUE, PETSC_TRUE, PETSC_TRUE};
  ic.grid_lo = ic.dom.lo;
  ic.grid_hi = ic.dom.hi;
  PetscFunctionReturn(0);
}
}  // namespace

PetscErrorCode SetupKelvinHelmholtz(SetupContext *sc) {
  PetscFunctionBegin;
  KHParams k;
  PetscOptionsBegin(sc->comm, sc->prefix, "Kelvin-Helmholtz setup (-setup kelvin_helmholtz)", "Setup");
  PetscCall(KHOptions(PetscOptionsObject, &k));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 1.0, PETSC_FALSE, 2)) PetscFunctionReturn(0);
  PetscCall(KHBuild(sc, "kelvin_helmholtz", k, PETSC_FALSE, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode SetupMagnetisedKH(SetupContext *sc) {
  PetscFunctionBegin;
  KHParams k;
  PetscReal beta = 1000;
  PetscOptionsBegin(sc->comm, sc->prefix, "Magnetised Kelvin-Helmholtz setup (-setup magnetised_kh)", "Setup");
  PetscCall(KHOptions(PetscOptionsObject, &k));
  PetscCall(PetscOptionsReal("-mkh_beta", "Plasma beta 2P/B^2 of the uniform B_x", "", beta, &beta, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 1.0, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  PetscCheck(beta > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-mkh_beta must be positive (got %g)", (double)beta);
  PetscCall(KHBuild(sc, "magnetised_kh", k, PETSC_TRUE, std::sqrt(2 * k.P0 / beta)));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
