// L1 errors of a Sod snapshot against the exact Riemann solution (Toro 2009, ch. 4):
//   sod_error SNAPSHOT.h5 [xmin xmax]   prints "L1 rho v P u: ..." (volume-weighted over fluid particles).
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/snapshot.hpp"
#include "sph/riemann_exact.hpp"

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  if (argc < 2) {
    std::fprintf(stderr, "usage: sod_error SNAPSHOT.h5 [xmin xmax]\n");
    return 2;
  }
  const double xmin = argc > 3 ? std::atof(argv[2]) : -0.4, xmax = argc > 3 ? std::atof(argv[3]) : 0.4;
  spmhd::io::SnapshotData sd;
  PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[1], &sd));
  const double gamma = sd.meta.gamma, t = sd.meta.time;
  spmhd::ExactRiemann rs({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, gamma);
  const auto &x = sd.fields["x"], &v = sd.fields["v"], &rho = sd.fields["rho"], &P = sd.fields["P"], &m = sd.fields["m"];
  const auto &u = sd.fields["u"], &flag = sd.fields["restart/flag"];
  double e[4] = {0, 0, 0, 0}, w = 0;
  for (PetscInt p = 0; p < sd.nlocal; ++p) {
    if (flag[p] != 0 || x[3 * p] < xmin || x[3 * p] > xmax) continue;
    const spmhd::PrimState s = rs.Sample(x[3 * p] / t);
    const double vol = m[p] / rho[p];
    e[0] += vol * std::fabs(rho[p] - s.rho);
    e[1] += vol * std::fabs(v[3 * p] - s.v);
    e[2] += vol * std::fabs(P[p] - s.P);
    e[3] += vol * std::fabs(u[p] - rs.InternalEnergy(s));
    w += vol;
  }
  std::printf("L1 rho v P u: %.6e %.6e %.6e %.6e\n", e[0] / w, e[1] / w, e[2] / w, e[3] / w);
  PetscCall(PetscFinalize());
  return 0;
}
