// L1 error of B_perp (the in-plane field component perpendicular to the wave vector) of an
// alfven_wave snapshot against the exact travelling solution (setups' AlfvenExactB):
//   alfven_error SNAPSHOT.h5 THETA_DEGREES   prints "L1 Bperp Bz: ..."
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/snapshot.hpp"
#include "setups/setups.hpp"

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  if (argc != 3) {
    std::fprintf(stderr, "usage: alfven_error SNAPSHOT.h5 THETA_DEGREES\n");
    return 2;
  }
  spmhd::io::SnapshotData s;
  PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[1], &s));
  const double th = std::atof(argv[2]) * M_PI / 180.0, t = s.meta.time;
  const double perp[3] = {-std::sin(th), std::cos(th), 0};
  const auto &x = s.fields["x"], &B = s.fields["B"];
  double e[2] = {0, 0};
  for (PetscInt p = 0; p < s.nlocal; ++p) {
    PetscReal Be[3];
    spmhd::AlfvenExactB(th, t, &x[3 * p], Be);
    double bn = 0, be = 0;
    for (int d = 0; d < 3; ++d) {
      bn += B[3 * p + d] * perp[d];
      be += Be[d] * perp[d];
    }
    e[0] += std::fabs(bn - be);
    e[1] += std::fabs(B[3 * p + 2] - Be[2]);
  }
  std::printf("L1 Bperp Bz: %.6e %.6e\n", e[0] / s.nlocal, e[1] / s.nlocal);
  PetscCall(PetscFinalize());
  return 0;
}
