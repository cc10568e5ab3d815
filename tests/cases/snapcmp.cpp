// Snapshot checks for the case tests.
//   snapcmp diff A.h5 B.h5 FIELD[,FIELD...] TOL   max |a-b| / max|a| per field <= TOL (TOL 0: bit-identical)
//   snapcmp const A.h5 FIELD VALUE TOL            max |f - VALUE| / |VALUE| over particles <= TOL
//   snapcmp region A.h5 FIELD COMP XMIN XMAX VALUE TOL   the same over particles with XMIN <= x <= XMAX
//   snapcmp maxabs A.h5 FIELD COMP                 prints max |f[COMP]| over particles
//   snapcmp time A.h5                              prints the snapshot's time attribute (%.17g)
//   snapcmp momentum A.h5                          prints |sum m v| / sum m |v| over particles
//   snapcmp divb A.h5                              prints mean and max over particles of h|div B| / max|B|
//                                                  (normalised by the largest field: fields with compact support)
//   snapcmp unchanged A.h5 B.h5 FIELD COMP XMIN XMAX TOL   particles with XMIN <= x_B <= XMAX have
//                                                  |f_B - f_A| <= TOL |f_A| (same ids: rows in id order)
// Prints the measured numbers; exit status 1 when a check fails.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "io/snapshot.hpp"

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  int fail = 0;
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "diff" && argc == 6) {
    spmhd::io::SnapshotData a, b;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[3], &b));
    const double tol = std::atof(argv[5]);
    std::stringstream ss(argv[4]);
    std::string f;
    if (a.nglobal != b.nglobal) {
      std::printf("particle counts differ: %lld vs %lld\n", (long long)a.nglobal, (long long)b.nglobal);
      fail = 1;
    }
    while (!fail && std::getline(ss, f, ',')) {
      const std::string &k = f;
      if (!a.fields.count(k) || !b.fields.count(k)) {
        std::printf("field %s missing\n", k.c_str());
        fail = 1;
        break;
      }
      const auto &x = a.fields[k], &y = b.fields[k];
      double scale = 0, diff = 0;
      for (size_t i = 0; i < x.size(); ++i) {
        scale = std::max(scale, std::fabs(x[i]));
        diff = std::max(diff, std::fabs(x[i] - y[i]));
      }
      const double rel = scale > 0 ? diff / scale : diff;
      const bool ok = tol == 0 ? diff == 0 : rel <= tol;
      std::printf("%-14s max|a-b|/max|a| = %.3e (tol %.1e) %s\n", k.c_str(), rel, tol, ok ? "ok" : "FAIL");
      fail |= !ok;
    }
  } else if (mode == "const" && argc == 6) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    const std::string k = argv[3];
    const double val = std::atof(argv[4]), tol = std::atof(argv[5]);
    if (!a.fields.count(k)) {
      std::printf("field %s missing\n", k.c_str());
      fail = 1;
    } else {
      double err = 0;
      for (double x : a.fields[k]) err = std::max(err, std::fabs(x - val) / std::fabs(val));
      const bool ok = err <= tol;
      std::printf("%s: max |f - %g|/%g = %.3e (tol %.1e) %s\n", k.c_str(), val, val, err, tol, ok ? "ok" : "FAIL");
      fail |= !ok;
    }
  } else if (mode == "region" && argc == 9) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    const std::string k = argv[3];
    const int comp = std::atoi(argv[4]);
    const double xmin = std::atof(argv[5]), xmax = std::atof(argv[6]), val = std::atof(argv[7]), tol = std::atof(argv[8]);
    const int nc = a.ncomp[k];
    const auto &f = a.fields[k], &x = a.fields["x"];
    double err = 0;
    int cnt = 0;
    for (PetscInt p = 0; p < a.nlocal; ++p) {
      if (x[3 * p] < xmin || x[3 * p] > xmax) continue;
      err = std::max(err, std::fabs(f[p * nc + comp] - val) / std::max(std::fabs(val), 1e-300));
      ++cnt;
    }
    const bool ok = cnt > 0 && err <= tol;
    std::printf("%s[%d] on x in [%g, %g] (%d particles): max rel dev from %g = %.3e (tol %.1e) %s\n", k.c_str(), comp, xmin, xmax, cnt, val, err,
                tol, ok ? "ok" : "FAIL");
    fail |= !ok;
  } else if (mode == "unchanged" && argc == 9) {
    spmhd::io::SnapshotData a, b;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[3], &b));
    const std::string k = argv[4];
    const int comp = std::atoi(argv[5]), nc = a.ncomp[k];
    const double xmin = std::atof(argv[6]), xmax = std::atof(argv[7]), tol = std::atof(argv[8]);
    const auto &fa = a.fields[k], &fb = b.fields[k], &x = b.fields["x"];
    double err = 0;
    int cnt = 0;
    for (PetscInt p = 0; p < b.nlocal && p < a.nlocal; ++p) {
      if (x[3 * p] < xmin || x[3 * p] > xmax) continue;
      const double va = fa[p * nc + comp], vb = fb[p * nc + comp];
      err = std::max(err, std::fabs(vb - va) / std::max(std::fabs(va), 1e-300));
      ++cnt;
    }
    const bool ok = cnt > 0 && err <= tol;
    std::printf("%s[%d] on x in [%g, %g] (%d particles): max rel change %.3e (tol %.1e) %s\n", k.c_str(), comp, xmin, xmax, cnt, err, tol,
                ok ? "ok" : "FAIL");
    fail |= !ok;
  } else if (mode == "maxabs" && argc == 5) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    const std::string k = argv[3];
    const int comp = std::atoi(argv[4]), nc = a.ncomp[k];
    double mx = 0;
    for (PetscInt p = 0; p < a.nlocal; ++p) mx = std::max(mx, std::fabs(a.fields[k][p * nc + comp]));
    std::printf("%.9e\n", mx);
  } else if (mode == "momentum" && argc == 3) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    const auto &m = a.fields["m"], &v = a.fields["v"];
    double p[3] = {0, 0, 0}, s = 0;
    for (PetscInt q = 0; q < a.nlocal; ++q) {
      const double *vq = &v[3 * q];
      for (int d = 0; d < 3; ++d) p[d] += m[q] * vq[d];
      s += m[q] * std::sqrt(vq[0] * vq[0] + vq[1] * vq[1] + vq[2] * vq[2]);
    }
    std::printf("%.6e\n", s > 0 ? std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / s : 0.0);
  } else if (mode == "time" && argc == 3) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    std::printf("%.17g\n", a.meta.time);
  } else if (mode == "divb" && argc == 3) {
    spmhd::io::SnapshotData a;
    PetscCall(spmhd::io::ReadSnapshot(PETSC_COMM_SELF, argv[2], &a));
    const auto &B = a.fields["B"], &dB = a.fields["divB"], &h = a.fields["h"];
    double Bmax = 0, sum = 0, mx = 0;
    for (PetscInt p = 0; p < a.nlocal; ++p) Bmax = std::max(Bmax, std::sqrt(B[3 * p] * B[3 * p] + B[3 * p + 1] * B[3 * p + 1] + B[3 * p + 2] * B[3 * p + 2]));
    for (PetscInt p = 0; p < a.nlocal; ++p) {
      const double e = h[p] * std::fabs(dB[p]) / Bmax;
      sum += e;
      mx = std::max(mx, e);
    }
    std::printf("%.6e %.6e\n", sum / std::max<PetscInt>(a.nlocal, 1), mx);
  } else {
    std::fprintf(stderr, "usage: snapcmp diff A.h5 B.h5 FIELDS TOL | snapcmp const A.h5 FIELD VALUE TOL\n");
    fail = 2;
  }
  PetscCall(PetscFinalize());
  return fail;
}
