// roberts-reference: an independent reference for the kinematic Roberts-flow dynamo. Fourier-Galerkin
// eigenvalue solve of the induction operator
//   dB/dt = curl(v x B) + eta Laplacian(B)                                      (kinematic induction)
// for the flow v = U0 [cos kx sin ky, -sin kx cos ky, sqrt(2) cos kx cos ky] (REFERENCES.md; Roberts
// 1972, Phil. Trans. R. Soc. A 271, 411) on the periodic cell (2 pi/k)^2, for fields
// B = exp(i k_z z + s t) sum_{m,n} b_mn exp(i k (m x + n y)), |m|, |n| <= N. Nothing here comes from
// the SPH code except the flow. The flow has the four wavevectors k (+-1, +-1), so it couples (m, n) to
// (m +- 1, n +- 1) and keeps the parity of m + n: class "even" holds the mean field (m, n) = (0, 0)
// (the seed of options/roberts_flow.opts), class "odd" the rest. Each coefficient is expanded in two
// real unit vectors perpendicular to q = (k m, k n, k_z), so div B = 0 exactly; curl(v x B) stays
// divergence-free mode by mode, so the Galerkin projection is exact on the retained modes:
//   ds b(p)/dt = i p x sum_j [ v_j x b(p - kappa_j) ] - eta |p|^2 b(p)
// with v_j the Fourier coefficients of v at kappa_j. The complex matrix M is handed to LAPACK (dgeev
// through PETSc's petscblaslapack.h) as the real matrix [[Re M, -Im M], [Im M, Re M]], whose spectrum
// is that of M and of conj(M) (the mode at -k_z, the same growth rates).
// Prints the field growth rate Re s of the fastest mode and the growth rate of E_mag, 2 Re s.
//   roberts-reference -kz 0.3,0.5,0.8 -rm 5 [-u0 1 -k 1 -N 8 -parity even|odd] [-rm_critical]
#include <petscsys.h>
// petscblaslapack.h needs petscsys.h first
#include <petscblaslapack.h>

#include <cmath>
#include <complex>
#include <vector>

namespace {

using cplx = std::complex<double>;

struct Problem {
  double u0, k, kz, eta;
  int N, parity;  // parity: 0 for m + n even, 1 for odd
};

struct Vec3 {
  cplx c[3];
};

// a x b for complex 3-vectors.
Vec3 Cross(const Vec3 &a, const Vec3 &b) {
  return {{a.c[1] * b.c[2] - a.c[2] * b.c[1], a.c[2] * b.c[0] - a.c[0] * b.c[2], a.c[0] * b.c[1] - a.c[1] * b.c[0]}};
}

// Two real orthonormal vectors perpendicular to q (q_z = k_z != 0, so q != 0).
void Basis(const double q[3], double e1[3], double e2[3]) {
  const double qp = std::hypot(q[0], q[1]), qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (qp == 0) {
    e1[0] = 1, e1[1] = 0, e1[2] = 0;
  } else {  // q x z / |q x z|: horizontal
    e1[0] = q[1] / qp, e1[1] = -q[0] / qp, e1[2] = 0;
  }
  e2[0] = (q[1] * e1[2] - q[2] * e1[1]) / qn;  // q x e1 / |q|
  e2[1] = (q[2] * e1[0] - q[0] * e1[2]) / qn;
  e2[2] = (q[0] * e1[1] - q[1] * e1[0]) / qn;
}

// Largest Re s of the truncated induction operator; *im gets Im s of that eigenvalue.
PetscErrorCode LeadingRate(const Problem &P, double *re, double *im) {
  PetscFunctionBegin;
  std::vector<int> index((2 * P.N + 1) * (2 * P.N + 1), -1);
  std::vector<int> mm, nn;
  for (int m = -P.N; m <= P.N; ++m)
    for (int n = -P.N; n <= P.N; ++n)
      if (((m + n) % 2 + 2) % 2 == P.parity) {
        index[(m + P.N) * (2 * P.N + 1) + (n + P.N)] = (int)mm.size();
        mm.push_back(m), nn.push_back(n);
      }
  const int nm = (int)mm.size(), nc = 2 * nm, nr = 2 * nc;
  std::vector<cplx> M((size_t)nc * nc, 0.0);  // column-major, row = (mode p, component beta)
  // Fourier coefficients of v at kappa = k (sx, sy): cos -> 1/2, sin -> sigma/(2i).
  struct Wave {
    int sx, sy;
    Vec3 v;
  };
  std::vector<Wave> waves;
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sy = -1; sy <= 1; sy += 2) {
      const cplx I(0, 1);
      waves.push_back({sx, sy, {{P.u0 * 0.5 * (double)sy / (2.0 * I), -P.u0 * (double)sx / (2.0 * I) * 0.5, P.u0 * std::sqrt(2.0) * 0.25}}});
    }
  for (int a = 0; a < nm; ++a) {  // column: source mode q, unit vector alpha
    const double q[3] = {P.k * mm[a], P.k * nn[a], P.kz};
    double eq[2][3];
    Basis(q, eq[0], eq[1]);
    for (int al = 0; al < 2; ++al) {
      const int col = 2 * a + al;
      const double q2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
      M[(size_t)col * nc + col] += -P.eta * q2;  // eta Laplacian
      const Vec3 b = {{eq[al][0], eq[al][1], eq[al][2]}};
      for (const Wave &w : waves) {  // target p = q + kappa_j
        const int pm = mm[a] + w.sx, pn = nn[a] + w.sy;
        if (std::abs(pm) > P.N || std::abs(pn) > P.N) continue;
        const int r = index[(pm + P.N) * (2 * P.N + 1) + (pn + P.N)];
        const double p[3] = {P.k * pm, P.k * pn, P.kz};
        const Vec3 ip = {{cplx(0, p[0]), cplx(0, p[1]), cplx(0, p[2])}};
        const Vec3 c = Cross(ip, Cross(w.v, b));  // i p x (v_j x b)
        double ep[2][3];
        Basis(p, ep[0], ep[1]);
        for (int be = 0; be < 2; ++be) M[(size_t)col * nc + 2 * r + be] += ep[be][0] * c.c[0] + ep[be][1] * c.c[1] + ep[be][2] * c.c[2];
      }
    }
  }
  std::vector<PetscScalar> A((size_t)nr * nr);  // real embedding, column-major
  for (int j = 0; j < nc; ++j)
    for (int i = 0; i < nc; ++i) {
      const cplx z = M[(size_t)j * nc + i];
      A[(size_t)j * nr + i] = z.real();
      A[(size_t)(j + nc) * nr + i + nc] = z.real();
      A[(size_t)j * nr + i + nc] = z.imag();
      A[(size_t)(j + nc) * nr + i] = -z.imag();
    }
  PetscBLASInt n, lwork, info, one = 1;
  PetscCall(PetscBLASIntCast(nr, &n));
  PetscCall(PetscBLASIntCast(8 * nr, &lwork));
  std::vector<PetscReal> wr(nr), wi(nr);
  std::vector<PetscScalar> work(8 * (size_t)nr);
  PetscScalar dummy;
  PetscCallBLAS("LAPACKgeev", LAPACKgeev_("N", "N", &n, A.data(), &n, wr.data(), wi.data(), &dummy, &one, &dummy, &one, work.data(), &lwork, &info));
  PetscCheck(info == 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "dgeev failed with info %d", (int)info);
  int best = 0;
  for (int i = 1; i < nr; ++i)
    if (wr[i] > wr[best]) best = i;
  *re = wr[best];
  *im = std::abs(wi[best]);
  PetscFunctionReturn(0);
}

// Rm at which the leading rate crosses zero, by bisection on log Rm in [lo, hi] to 1e-6 (eta = U0/(Rm k)).
PetscErrorCode CriticalRm(Problem P, double lo, double hi, double *rmc) {
  PetscFunctionBegin;
  double re, im;
  P.eta = P.u0 / (lo * P.k);
  PetscCall(LeadingRate(P, &re, &im));
  PetscCheck(re < 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-rm_low %g already grows (s = %g)", lo, re);
  P.eta = P.u0 / (hi * P.k);
  PetscCall(LeadingRate(P, &re, &im));
  PetscCheck(re > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-rm_high %g does not grow (s = %g)", hi, re);
  while (hi / lo > 1 + 1e-6) {
    const double mid = std::sqrt(lo * hi);
    P.eta = P.u0 / (mid * P.k);
    PetscCall(LeadingRate(P, &re, &im));
    (re > 0 ? hi : lo) = mid;
  }
  *rmc = std::sqrt(lo * hi);
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, "roberts-reference: Fourier-Galerkin growth rates of the Roberts-flow dynamo\n"));
  Problem P{1.0, 1.0, 0.5, 0.2, 8, 0};
  PetscReal rm = 5, eta = -1, rlo = 0.5, rhi = 20, kz[64] = {0.5};
  PetscInt nkz = 64;
  PetscBool critical = PETSC_FALSE, kzset;
  const char *const parities[] = {"even", "odd", "Parity", "", nullptr};
  PetscEnum parity = (PetscEnum)0;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Roberts-flow reference", "");
  PetscCall(PetscOptionsReal("-u0", "Flow amplitude U0", "", P.u0, &P.u0, nullptr));
  PetscCall(PetscOptionsReal("-k", "Flow wavenumber k (cell (2 pi/k)^2)", "", P.k, &P.k, nullptr));
  PetscCall(PetscOptionsRealArray("-kz", "Field wavenumbers along z (one line each)", "", kz, &nkz, &kzset));
  PetscCall(PetscOptionsReal("-rm", "Magnetic Reynolds number U0/(eta k)", "", rm, &rm, nullptr));
  PetscCall(PetscOptionsReal("-eta", "Resistivity (overrides -rm when given)", "", eta, &eta, nullptr));
  PetscCall(PetscOptionsInt("-N", "Fourier truncation |m|, |n| <= N", "", P.N, &P.N, nullptr));
  PetscCall(PetscOptionsEnum("-parity", "Modes with m + n even (holds the mean field) or odd", "", parities, parity, &parity, nullptr));
  PetscCall(PetscOptionsBool("-rm_critical", "Find the critical Rm (leading rate 0) at each k_z", "", critical, &critical, nullptr));
  PetscCall(PetscOptionsReal("-rm_low", "Lower end of the critical-Rm bracket", "", rlo, &rlo, nullptr));
  PetscCall(PetscOptionsReal("-rm_high", "Upper end of the critical-Rm bracket", "", rhi, &rhi, nullptr));
  PetscOptionsEnd();
  if (!kzset) nkz = 1;
  PetscCheck(P.k > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-k must be positive (got %g)", P.k);
  PetscCheck(P.N >= 1, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-N must be at least 1 (got %d)", P.N);
  PetscCheck(eta >= 0 || rm > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-rm must be positive (got %g)", rm);
  P.parity = (int)parity;
  for (PetscInt i = 0; i < nkz; ++i) {
    PetscCheck(kz[i] > 0, PETSC_COMM_WORLD, PETSC_ERR_ARG_OUTOFRANGE, "-kz must be positive (got %g)", kz[i]);
    P.kz = kz[i];
    if (critical) {
      double rmc = 0;
      PetscCall(CriticalRm(P, rlo, rhi, &rmc));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "critical Rm: %.6g (k_z = %g, N = %d, parity %s)\n", rmc, P.kz, P.N, parities[parity]));
    } else {
      P.eta = eta >= 0 ? eta : P.u0 / (rm * P.k);
      double re, im;
      PetscCall(LeadingRate(P, &re, &im));
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "field growth rate: Re s = %.10g  Im s = %.4g  E_mag growth rate: %.10g  (k_z = %g, eta = %g, N = %d, parity %s)\n", re, im, 2 * re, P.kz, P.eta, P.N, parities[parity]));
    }
  }
  PetscCall(PetscFinalize());
  return 0;
}
