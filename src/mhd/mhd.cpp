#include "mhd/mhd.hpp"

#include <cmath>

#include "core/tight.hpp"
#include "mhd/pairs.hpp"
#include "mhd/potentials.hpp"

namespace spmhd {

void MhdRegisterSlots(const Params &par, StateLayout *lay) {
  if (par.mhd.on) MhdFormulation(par).slots(par, lay);
}

void MhdFillFields(const Params &par, const StateLayout &lay, PetscInt begin, PetscInt end, LocalParticles &lp) {
  const bool over_rho = par.mhd.induction == Induction::BOverRho;
  if (over_rho) {
    lp.iBS = -1;
    if ((PetscInt)lp.B.size() < 3 * lp.nloc) ResizeTight(lp.B, 3 * lp.nloc);
  } else {  // B is read from its state slot: no copy
    lp.iBS = lay.iB;
    std::vector<PetscReal>().swap(lp.B);
  }
  if ((PetscInt)lp.psi.size() < lp.nloc) ResizeTight(lp.psi, lp.nloc);
  const PetscReal psifac = par.mhd.cleaning == Cleaning::Constrained ? lp.ch : 1.0;
  for (PetscInt i = begin; i < end; ++i) {
    const PetscReal *s = &lp.S[i * lay.nvar];
    if (over_rho)
      for (int d = 0; d < 3; ++d) lp.B[3 * i + d] = lp.Q(i, qRho) * s[lay.iB + d];
    lp.psi[i] = lay.ipsi >= 0 ? psifac * s[lay.ipsi] : 0.0;
  }
}

void MhdSignalSpeeds(const Params &par, LocalParticles &lp) {
  for (PetscInt i = 0; i < lp.nown; ++i) {
    const PetscReal c = lp.Q(i, qCs);
    if (!par.mhd.on) {
      lp.Q(i, qVsig) = c;
      continue;
    }
    const PetscReal *B = lp.Bv(i);
    const PetscReal vA2 = (B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) / (par.mhd.mu0 * lp.Q(i, qRho));
    lp.Q(i, qVsig) = std::sqrt(c * c + vA2);
  }
}

PetscErrorCode MhdCleaningSpeed(MPI_Comm comm, const Params &par, LocalParticles &lp) {
  PetscFunctionBegin;
  PetscReal vmax = 0;
  for (PetscInt i = 0; i < lp.nown; ++i) vmax = std::max(vmax, lp.Q(i, qVsig));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &vmax, 1, MPIU_REAL, MPI_MAX, comm));
  lp.ch = par.mhd.ch_factor * vmax;
  PetscFunctionReturn(0);
}

namespace {

// grad B_i (difference form) as a 3x3 tensor g[k][l] = d B_l / d x_k.
template <class K>
void GradB(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscInt i, PetscReal g[3][3]) {
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) g[k][l] = 0;
  const PetscReal *Bi = lp.Bv(i);
  GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal r, const PetscReal *dx, PetscReal F, PetscReal) {
    const PetscReal *Bj = lp.Bv(j);
    const PetscReal w = lp.Q(j, qM) * F / r;
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) g[k][l] += w * dx[k] * (Bi[l] - Bj[l]);
  });
  const PetscReal norm = -1.0 / (lp.Q(i, qOmega) * lp.Q(i, qRho));
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l) g[k][l] *= norm;
}

}  // namespace

PetscErrorCode MhdDivCurlB(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscReal *divB,
                           PetscReal *curlB) {
  PetscFunctionBegin;
  kernels::Dispatch(par.kernel, [&](auto kern) {
    using K = decltype(kern);
    for (PetscInt i = 0; i < lp.nown; ++i) {
      PetscReal g[3][3];
      GradB<K>(par, nl, lp, i, g);
      divB[i] = g[0][0] + g[1][1] + g[2][2];
      if (curlB) {
        curlB[3 * i + 0] = g[1][2] - g[2][1];
        curlB[3 * i + 1] = g[2][0] - g[0][2];
        curlB[3 * i + 2] = g[0][1] - g[1][0];
      }
    }
    return 0;
  });
  PetscFunctionReturn(0);
}

PetscErrorCode MhdSmoothB(const Params &par, const NeighbourList &nl, const LocalParticles &lp, PetscReal *Bs) {
  PetscFunctionBegin;
  kernels::Dispatch(par.kernel, [&](auto kern) {
    using K = decltype(kern);
    const int dim = (int)par.dim;
    for (PetscInt i = 0; i < lp.nown; ++i) {
      const PetscReal w0 = K::sigma(dim) * IntPow(1.0 / lp.Q(i, qH), dim) * K::f(0.0) * lp.Q(i, qM) / lp.Q(i, qRho);
      PetscReal sum[3] = {w0 * lp.Bv(i)[0], w0 * lp.Bv(i)[1], w0 * lp.Bv(i)[2]}, norm = w0;
      GatherPairs<K>(par, nl, lp, i, [&](PetscInt j, PetscReal, const PetscReal *, PetscReal, PetscReal W) {
        const PetscReal w = lp.Q(j, qM) / lp.Q(j, qRho) * W;
        for (int d = 0; d < 3; ++d) sum[d] += w * lp.Bv(j)[d];
        norm += w;
      });
      for (int d = 0; d < 3; ++d) Bs[3 * i + d] = sum[d] / norm;
    }
    return 0;
  });
  PetscFunctionReturn(0);
}

}  // namespace spmhd
