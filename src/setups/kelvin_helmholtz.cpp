// Kelvin-Helmholtz instability of McNally, Lyra & Passy (2012, ApJS 201, 18): periodic [0,1]^2,
// rho 1 (outer) | 2 (inner), v_x +0.5 | -0.5 with exponential ramps of width L = 0.025 at
// y = 0.25, 0.75, P = 2.5, gamma = 5/3, seed v_y = 0.01 sin(4 pi x). A uniform lattice with
// particle masses m = rho(y) dx dy (unequal masses keep the lattice isotropic through the ramps).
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
}  // namespace

PetscErrorCode SetupKelvinHelmholtz(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 64;
  PetscReal rho1 = 1, rho2 = 2, v1 = 0.5, v2 = -0.5, L = 0.025, P0 = 2.5, amp = 0.01;
  PetscOptionsBegin(sc->comm, sc->prefix, "Kelvin-Helmholtz setup (-setup kelvin_helmholtz)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x and y", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsReal("-kh_rho1", "Outer density", "", rho1, &rho1, nullptr));
  PetscCall(PetscOptionsReal("-kh_rho2", "Inner density", "", rho2, &rho2, nullptr));
  PetscCall(PetscOptionsReal("-kh_v1", "Outer x velocity", "", v1, &v1, nullptr));
  PetscCall(PetscOptionsReal("-kh_v2", "Inner x velocity", "", v2, &v2, nullptr));
  PetscCall(PetscOptionsReal("-kh_ramp", "Ramp width L", "", L, &L, nullptr));
  PetscCall(PetscOptionsReal("-kh_P", "Pressure", "", P0, &P0, nullptr));
  PetscCall(PetscOptionsReal("-kh_seed", "Amplitude of the v_y seed", "", amp, &amp, nullptr));
  PetscOptionsEnd();
  ic.gamma = 5.0 / 3.0;
  ic.t_final = 1.0;
  if (sc->phase == SetupContext::Phase::Defaults) {
    if (!sc->dim_set) sc->par->dim = 2;
    PetscFunctionReturn(0);
  }
  PetscCheck(sc->par->dim == 2, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup kelvin_helmholtz needs -dim 2");
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  PetscCheck(L > 0 && rho1 > 0 && rho2 > 0 && P0 > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-kh_ramp, -kh_rho1, -kh_rho2, -kh_P must be positive");
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscInt n[3] = {nx, nx, 1};
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  std::vector<PetscReal> x;
  PetscCall(LatticePoints(sc->comm, 2, n, lo, hi, PETSC_FALSE, &x));
  const PetscInt64 N = (PetscInt64)(x.size() / 3);
  PetscInt64 b, e;
  EvenSplit(sc->comm, N, &b, &e);
  const PetscReal dA = 1.0 / (PetscReal)N;
  for (PetscInt64 p = b; p < e; ++p) {
    const PetscReal *xp = &x[3 * p];
    const PetscReal rho = Ramp(xp[1], rho1, rho2, L);
    const PetscReal v[3] = {Ramp(xp[1], v1, v2, L), amp * std::sin(4 * PETSC_PI * xp[0]), 0};
    const PetscReal m = rho * dA;
    ic.Push(xp, v, P0 / ((gamma - 1) * rho), m, sc->par->hfact * std::sqrt(m / rho), 0);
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

}  // namespace spmhd
