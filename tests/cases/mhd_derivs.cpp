// SPMHD derivative accuracy on a periodic lattice with the analytic fields of -setup lattice:
//   B = B0 (sin kx + sin ky, sin kx, sin ky), v = v0 (sin ky, sin kx, sin kx), k = 2 pi.
//   mhd_derivs SNAP B0 v0            relative L2 errors of div B, curl B, dB/dt, Lorentz acceleration
//   mhd_derivs --ar SNAP_AR SNAP_ID  magnetic-energy rate of the artificial-resistivity part (must be < 0)
// Snapshot at t = 0 of a run with -av_alpha 0 (no viscosity) and the default layout
// (x, v, u, B: B rates in restart/rate slots 7-9).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "io/snapshot.hpp"

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  using spmhd::io::SnapshotData;
  if (argc == 4 && !std::strcmp(argv[1], "--ar")) {
    SnapshotData a, b;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[3], &b));
    const int nv = (int)a.meta.extra_int["nvar"];
    const auto &ra = a.fields["restart/rate"], &rb = b.fields["restart/rate"], &B = a.fields["B"], &m = a.fields["m"], &rho = a.fields["rho"];
    double dE = 0, ref = 0;
    for (PetscInt p = 0; p < a.nlocal; ++p)
      for (int d = 0; d < 3; ++d) {
        dE += m[p] * B[3 * p + d] * (ra[p * nv + 7 + d] - rb[p * nv + 7 + d]) / rho[p];
        ref += m[p] * std::fabs(B[3 * p + d] * rb[p * nv + 7 + d]) / rho[p];
      }
    std::printf("dEmag/dt(AR) %.6e relative %.6e\n", dE, dE / ref);
  } else if (argc == 4) {
    SnapshotData s;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[1], &s));
    const double B0 = std::atof(argv[2]), v0 = std::atof(argv[3]), k = 2 * M_PI;
    const int nv = (int)s.meta.extra_int["nvar"];
    const auto &x = s.fields["x"], &divB = s.fields["divB"], &curlB = s.fields["curlB"], &rate = s.fields["restart/rate"];
    const auto &rho = s.fields["rho"];
    double e[4] = {0, 0, 0, 0}, n[4] = {0, 0, 0, 0};
    for (PetscInt p = 0; p < s.nlocal; ++p) {
      const double sx = std::sin(k * x[3 * p]), cx = std::cos(k * x[3 * p]), sy = std::sin(k * x[3 * p + 1]), cy = std::cos(k * x[3 * p + 1]);
      const double B[3] = {B0 * (sx + sy), B0 * sx, B0 * sy};
      const double dxB[3] = {B0 * k * cx, B0 * k * cx, 0}, dyB[3] = {B0 * k * cy, 0, B0 * k * cy};
      const double dxv[3] = {0, v0 * k * cx, v0 * k * cx}, dyv[3] = {v0 * k * cy, 0, 0};
      const double div = dxB[0] + dyB[1];
      const double curl[3] = {dyB[2], -dxB[2], dxB[1] - dyB[0]};
      double dBdt[3], acc[3];
      for (int d = 0; d < 3; ++d) dBdt[d] = B[0] * dxv[d] + B[1] * dyv[d];  // (B.grad) v - B div v, div v = 0
      const double gB2[3] = {B[0] * dxB[0] + B[1] * dxB[1] + B[2] * dxB[2], B[0] * dyB[0] + B[1] * dyB[1] + B[2] * dyB[2], 0};
      for (int d = 0; d < 3; ++d) acc[d] = (B[0] * dxB[d] + B[1] * dyB[d] + B[d] * div - gB2[d]) / rho[p];  // (div M)/rho, mu0 = 1
      e[0] += std::pow(divB[p] - div, 2);
      n[0] += div * div;
      for (int d = 0; d < 3; ++d) {
        e[1] += std::pow(curlB[3 * p + d] - curl[d], 2);
        n[1] += curl[d] * curl[d];
        e[2] += std::pow(rate[p * nv + 7 + d] - dBdt[d], 2);
        n[2] += dBdt[d] * dBdt[d];
        e[3] += std::pow(rate[p * nv + 3 + d] - acc[d], 2);
        n[3] += acc[d] * acc[d];
      }
    }
    std::printf("relL2 divB curlB dBdt accel: %.6e %.6e %.6e %.6e\n", std::sqrt(e[0] / n[0]), std::sqrt(e[1] / n[1]),
                std::sqrt(e[2] / n[2]), std::sqrt(e[3] / n[3]));
  } else {
    std::fprintf(stderr, "usage: mhd_derivs SNAP B0 v0 | mhd_derivs --ar SNAP_AR SNAP_IDEAL\n");
    return 2;
  }
  PetscCall(PetscFinalize());
  return 0;
}
