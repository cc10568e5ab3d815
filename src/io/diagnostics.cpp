#include "io/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/guards.hpp"
#include "mhd/mhd.hpp"

namespace spmhd {

namespace {
// E_mag = sum m B^2/(2 mu0 rho), the cleaning energy sum m psi^2/(2 mu0 c_h^2 rho) and the
// h|div B|/|B| statistics at the state U. With -mhd_formulation b, when the last pass was taken at
// the positions of U (the leapfrog's one evaluation per step, or an output pass), its rho, h, c_h
// and the force pass's div B serve, with B and psi from U: no neighbour search and no density
// pass (div B is then that of the step's force evaluation, as in Phantom). Otherwise (potentials,
// Runge-Kutta stages, -diag_fresh) a density pass at U on the current list and a div B pass.
PetscErrorCode MagneticDiagnostics(Model &md, Rhs &rhs, Vec U, Diagnostics *dg) {
  PetscFunctionBegin;
  const StateLayout &lay = md.lay;
  const MhdParams &mp = md.par.mhd;
  VecArrayRead u;
  PetscInt n;
  PetscCall(VecGetLocalSize(U, &n));
  n /= lay.nvar;
  PetscCall(u.Get(U));
  // Every rank takes the same branch (the density pass is collective): round-off motion of a few
  // particles on one rank (a force-free field at rest) must not split the ranks.
  int last_local = !md.ctl.diag_fresh && mp.formulation == Formulation::B && rhs.DivBLast() && rhs.SawPositions(u.data(), n), last_all;
  PetscCall(u.Restore());
  PetscCallMPI(MPI_Allreduce(&last_local, &last_all, 1, MPI_INT, MPI_LAND, md.comm));
  const bool last = last_all != 0;
  std::vector<PetscReal> divB;
  const PetscReal *dB = rhs.DivBLast();
  if (!last) {
    PetscCall(rhs.Density(U));
    divB.resize(rhs.Local().nown);
    PetscCall(MhdDivCurlB(md.par, rhs.List(), rhs.Local(), divB.data(), nullptr));
    dB = divB.data();
  }
  const LocalParticles &lp = rhs.Local();
  PetscCall(u.Get(U));
  PetscReal loc[4] = {0, 0, 0, 0}, mx = 0;  // emag, eclean, sum err, count
  const PetscReal mu0 = mp.mu0, ch2 = lp.ch * lp.ch;
  const PetscReal psifac = mp.cleaning == Cleaning::Constrained ? lp.ch : 1.0;  // the psi slot holds psi/c_h (constrained)
  for (PetscInt p = 0; p < lp.nown; ++p) {
    const PetscReal m = lp.Q(p, qM), rho = lp.Q(p, qRho);
    PetscReal Bs[3], psi = lp.psi.empty() ? 0 : lp.psi[p];
    const PetscReal *B = lp.Bv(p);
    if (last) {  // B and psi of the state U itself
      const PetscReal f = mp.induction == Induction::BOverRho ? rho : 1.0;
      for (int d = 0; d < 3; ++d) Bs[d] = f * u[p * lay.nvar + lay.iB + d];
      B = Bs;
      if (lay.ipsi >= 0) psi = psifac * u[p * lay.nvar + lay.ipsi];
    }
    const PetscReal B2 = B[0] * B[0] + B[1] * B[1] + B[2] * B[2];
    loc[0] += 0.5 * m * B2 / (mu0 * rho);
    if (lay.ipsi >= 0 && ch2 > 0) loc[1] += 0.5 * m * psi * psi / (mu0 * ch2 * rho);
    if (B2 > 0 && lp.Q(p, qFlag) == 0) {
      const PetscReal e = lp.Q(p, qH) * std::fabs(dB[p]) / std::sqrt(B2);
      loc[2] += e;
      loc[3] += 1;
      mx = std::max(mx, e);
    }
  }
  PetscCall(u.Restore());
  PetscReal glob[4];
  PetscCallMPI(MPI_Allreduce(loc, glob, 4, MPIU_REAL, MPI_SUM, md.comm));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &mx, 1, MPIU_REAL, MPI_MAX, md.comm));
  dg->emag = glob[0];
  dg->eclean = glob[1];
  dg->divB_mean = glob[3] > 0 ? glob[2] / glob[3] : 0;
  dg->divB_max = mx;
  PetscFunctionReturn(0);
}
}  // namespace

PetscErrorCode ComputeDiagnostics(Model &md, Rhs &rhs, Vec U, Diagnostics *dg) {
  PetscFunctionBegin;
  VecArrayRead ua;
  PetscInt n;
  PetscCall(VecGetLocalSize(U, &n));
  n /= md.lay.nvar;
  SwarmField<PetscReal> mass;
  PetscCall(mass.Get(md.store.swarm, fields::kMass));
  PetscCall(ua.Get(U));
  const PetscScalar *u = ua.data();
  PetscReal loc[5] = {0, 0, 0, 0, 0};
  for (PetscInt p = 0; p < n; ++p) {
    const PetscScalar *s = u + p * md.lay.nvar;
    const PetscReal m = mass[p];
    const PetscReal *v = s + md.lay.iv;
    loc[0] += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (md.lay.iu >= 0) loc[1] += m * s[md.lay.iu];
    for (int d = 0; d < 3; ++d) loc[2 + d] += m * v[d];
  }
  PetscCall(ua.Restore());
  PetscCall(mass.Restore());
  if (md.par.mhd.on) PetscCall(MagneticDiagnostics(md, rhs, U, dg));
  PetscReal glob[5];
  PetscCallMPI(MPI_Allreduce(loc, glob, 5, MPIU_REAL, MPI_SUM, md.comm));
  dg->ekin = glob[0];
  dg->eint = glob[1];
  for (int d = 0; d < 3; ++d) dg->p[d] = glob[2 + d];
  dg->etot = dg->ekin + dg->eint + dg->emag;
  PetscFunctionReturn(0);
}


}  // namespace spmhd
