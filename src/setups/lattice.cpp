// Uniform periodic box on a cubic or close-packed (hexagonal / fcc) lattice, optionally with
// position noise and random velocities: the density and halo tests and the throughput benchmark.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

PetscErrorCode SetupLattice(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt n[3] = {16, 16, 16};
  PetscBool close_packed = PETSC_FALSE;
  PetscReal rho0 = 1, P0 = 1, noise = 0, vnoise = 0, B0 = 0, v0 = 0;
  const char *types[] = {"cubic", "close_packed"};
  PetscInt type = 0;
  PetscOptionsBegin(sc->comm, sc->prefix, "Uniform lattice setup (-setup lattice)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Lattice points along x (cells for close_packed in 3D)", "", n[0], &n[0], nullptr));
  n[1] = n[2] = n[0];
  PetscCall(PetscOptionsInt("-ny", "Lattice points along y", "", n[1], &n[1], nullptr));
  PetscCall(PetscOptionsInt("-nz", "Lattice points along z", "", n[2], &n[2], nullptr));
  PetscCall(PetscOptionsEList("-lattice_type", "Lattice", "", types, 2, types[0], &type, nullptr));
  close_packed = type == 1 ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(PetscOptionsReal("-lattice_rho", "Density", "", rho0, &rho0, nullptr));
  PetscCall(PetscOptionsReal("-lattice_P", "Pressure", "", P0, &P0, nullptr));
  PetscCall(PetscOptionsReal("-lattice_noise", "Random displacement, in lattice spacings", "", noise, &noise, nullptr));
  PetscCall(PetscOptionsReal("-lattice_vnoise", "Random velocity amplitude, in sound speeds", "", vnoise, &vnoise, nullptr));
  PetscCall(PetscOptionsReal("-lattice_B0", "Sine field B = B0 (sin 2pi x + sin 2pi y, sin 2pi x, sin 2pi y) (0: hydro)", "", B0, &B0, nullptr));
  PetscCall(PetscOptionsReal("-lattice_v0", "Sine flow v = v0 (sin 2pi y, sin 2pi x, sin 2pi x) added to the noise", "", v0, &v0, nullptr));
  PetscOptionsEnd();
  ic.mhd = B0 != 0 ? PETSC_TRUE : PETSC_FALSE;
  ic.gamma = 5.0 / 3.0;
  ic.t_final = 0.1;
  if (sc->phase == SetupContext::Phase::Defaults) PetscFunctionReturn(0);
  const int dim = (int)sc->par->dim;
  for (int d = 0; d < dim; ++d)
    PetscCheck(n[d] > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-n%c must be positive (got %" PetscInt_FMT ")", "xyz"[d], n[d]);
  PetscCheck(rho0 > 0 && P0 > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-lattice_rho and -lattice_P must be positive");
  PetscCheck(!(close_packed && dim == 2 && n[1] % 2), sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-ny must be even for a periodic hexagonal lattice");
  // Box: unit spacing scaled so the x length is 1; the hexagonal box is sqrt(3)/2 shorter in y.
  PetscReal lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  const PetscReal a = 1.0 / (PetscReal)n[0];
  for (int d = 0; d < dim; ++d) hi[d] = a * n[d];
  if (close_packed && dim == 2) hi[1] = a * n[1] * std::sqrt(3.0) / 2.0;
  PetscReal vol = 1;
  for (int d = 0; d < dim; ++d) vol *= hi[d] - lo[d];
  std::vector<PetscReal> x;
  PetscCall(LatticePoints(sc, dim, n, lo, hi, close_packed, &x));
  const PetscInt64 N = (PetscInt64)(x.size() / 3);
  PetscInt64 b, e;
  EvenSplit(sc->comm, N, &b, &e);
  const PetscReal m = rho0 * vol / (PetscReal)N;
  const PetscReal h = sc->par->hfact * std::pow(m / rho0, 1.0 / dim);
  const PetscReal u = P0 / ((ic.gamma - 1) * rho0);
  const PetscReal cs = std::sqrt(ic.gamma * P0 / rho0);
  const PetscReal spacing = std::pow(vol / (PetscReal)N, 1.0 / dim);
  for (PetscInt64 p = b; p < e; ++p) {
    PetscReal xp[3], vp[3] = {0, 0, 0};
    for (int d = 0; d < 3; ++d) {
      xp[d] = x[3 * p + d];
      if (d < dim) {
        xp[d] += noise * spacing * HashUniform((uint64_t)p, (uint64_t)d);
        vp[d] = vnoise * cs * HashUniform((uint64_t)p, (uint64_t)(3 + d));
      }
    }
    const PetscReal sx = std::sin(2 * PETSC_PI * xp[0]), sy = dim > 1 ? std::sin(2 * PETSC_PI * xp[1]) : 0;
    vp[0] += v0 * sy;
    vp[1] += v0 * sx;
    vp[2] += v0 * sx;
    const PetscReal Bp[3] = {B0 * (sx + sy), B0 * sx, B0 * sy};
    if (ic.mhd) ic.Push(xp, vp, u, m, h, 0, Bp);
    else ic.Push(xp, vp, u, m, h, 0);
  }
  ic.id_offset = b;
  ic.dom.dim = dim;
  for (int d = 0; d < 3; ++d) {
    ic.dom.lo[d] = lo[d];
    ic.dom.hi[d] = d < dim ? hi[d] : 1.0;
    ic.dom.periodic[d] = PETSC_TRUE;
    ic.grid_lo[d] = ic.dom.lo[d];
    ic.grid_hi[d] = ic.dom.hi[d];
  }
  PetscFunctionReturn(0);
}

}  // namespace spmhd
