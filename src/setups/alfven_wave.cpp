// Circularly polarised Alfven wave (Toth 2000, J. Comput. Phys. 161, 605; Price et al. 2018,
// PASA 35, e031, sec. 5.6.1): rho 1, P 0.1, B_par 1, v_perp = B_perp = 0.1 sin(2 pi x_par),
// v_z = B_z = 0.1 cos(2 pi x_par), gamma 5/3, x_par = x cos th + y sin th with th given by
// -alfven_angle (degrees), perp direction (-sin th, cos th), in the periodic box
// [0, 1/cos th] x [0, 1/sin th] (one wavelength along x_par). v = +B_perp (Toth's convention):
// the wave travels in -x_par at v_A = 1, period 1. A square-as-possible cubic lattice (nx along x,
// ny = round(nx Ly/Lx)); -dim 3 adds -nz periodic layers in z. -alfven_close_packed (3D): the
// face-centred cubic lattice instead (Price et al. 2018 use a close-packed one): cells of side about
// sqrt(2) dx, dx = Lx/nx, so that the nearest-neighbour distance is dx and the number density
// sqrt(2)/dx^3, as in a close-packed lattice of nx particles along x; the box height stays nz dx.
#include <cmath>

#include "setups/setups.hpp"

namespace spmhd {

namespace {
constexpr PetscReal kAmp = 0.1, kBpar = 1.0, kRho = 1.0, kP = 0.1;

// Field B and, unless v is null, velocity v = B - B_par e_par of the wave at time t.
void AlfvenState(PetscReal theta, PetscReal t, const PetscReal x[3], PetscReal B[3], PetscReal v[3]) {
  const PetscReal c = std::cos(theta), s = std::sin(theta);
  const PetscReal phase = 2 * PETSC_PI * (x[0] * c + x[1] * s + t);
  const PetscReal bperp = kAmp * std::sin(phase), bz = kAmp * std::cos(phase);
  B[0] = kBpar * c - bperp * s;
  B[1] = kBpar * s + bperp * c;
  B[2] = bz;
  if (v) {
    v[0] = -bperp * s;
    v[1] = bperp * c;
    v[2] = bz;
  }
}
}  // namespace

void AlfvenExactB(PetscReal theta, PetscReal t, const PetscReal x[3], PetscReal B[3]) { AlfvenState(theta, t, x, B, nullptr); }

PetscErrorCode SetupAlfvenWave(SetupContext *sc) {
  PetscFunctionBegin;
  InitialConditions &ic = *sc->ic;
  PetscInt nx = 64, nz = 6;
  PetscReal angle = 30;
  PetscBool close_packed = PETSC_FALSE;
  PetscOptionsBegin(sc->comm, sc->prefix, "Circularly polarised Alfven wave setup (-setup alfven_wave)", "Setup");
  PetscCall(PetscOptionsInt("-nx", "Particles along x (ny = round(nx Ly/Lx) for near-square spacing)", "", nx, &nx, nullptr));
  PetscCall(PetscOptionsInt("-nz", "Particle layers along z (3D), at the x spacing", "", nz, &nz, nullptr));
  PetscCall(PetscOptionsReal("-alfven_angle", "Angle of the wave vector to the x axis, degrees (0 < angle < 90)", "", angle, &angle, nullptr));
  PetscCall(PetscOptionsBool("-alfven_close_packed", "3D: face-centred cubic (close-packed) lattice instead of the cubic one", "", close_packed,
                             &close_packed, nullptr));
  PetscOptionsEnd();
  if (SetupDefaults(sc, 5.0 / 3.0, 1.0, PETSC_TRUE, 2)) PetscFunctionReturn(0);
  const int dim = (int)sc->par->dim;
  PetscCheck(dim == 2 || dim == 3, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-setup alfven_wave supports -dim 2 and -dim 3 (got %d)", dim);
  PetscCheck(nx > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nx must be positive (got %" PetscInt_FMT ")", nx);
  PetscCheck(dim == 2 || nz > 0, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-nz must be positive (got %" PetscInt_FMT ")", nz);
  PetscCheck(angle > 0 && angle < 90, sc->comm, PETSC_ERR_ARG_OUTOFRANGE, "-alfven_angle must lie in (0, 90) degrees (got %g)", (double)angle);
  const PetscReal gamma = sc->par->gamma > 1 ? sc->par->gamma : ic.gamma;
  const PetscReal theta = angle * PETSC_PI / 180.0;
  PetscCheck(!close_packed || dim == 3, sc->comm, PETSC_ERR_ARG_INCOMP, "-alfven_close_packed needs -dim 3 (got %d)", dim);
  const PetscReal Lx = 1.0 / std::cos(theta), Ly = 1.0 / std::sin(theta), dx = Lx / (PetscReal)nx;
  const PetscReal cell = close_packed ? std::sqrt(2.0) * dx : dx;  // lattice cell side
  const PetscInt n[3] = {std::max<PetscInt>(1, (PetscInt)std::lround(Lx / cell)), std::max<PetscInt>(1, (PetscInt)std::lround(Ly / cell)),
                         std::max<PetscInt>(1, (PetscInt)std::lround(nz * dx / cell))};
  const PetscReal lo[3] = {0, 0, 0}, hi[3] = {Lx, Ly, nz * dx};
  PetscCall(PeriodicBoxBuild(
      sc, n, lo, hi, kRho, gamma,
      [theta](const PetscReal x[3], PetscReal v[3], PetscReal *P, PetscReal B[3]) {
        AlfvenState(theta, 0, x, B, v);
        *P = kP;
      },
      nullptr, 0, close_packed));
  ic.exact_B = [theta](const PetscReal x[3], PetscReal t, PetscReal B[3]) { AlfvenExactB(theta, t, x, B); };
  PetscFunctionReturn(0);
}

}  // namespace spmhd
