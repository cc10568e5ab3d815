// The per-RHS working set seen by the SPH passes: owned particles first, then ghosts.
#pragma once
#include <petscsys.h>

#include <vector>

#include "core/context.hpp"
#include "neighbours/neighbour_list.hpp"

namespace spmhd {

// x^n for a small integer n >= 0 (kernel normalisations h^-dim, h^-(dim+1)) without std::pow.
inline PetscReal IntPow(PetscReal x, int n) {
  PetscReal r = 1;
  for (int k = 0; k < n; ++k) r *= x;
  return r;
}

struct LocalParticles {
  PetscInt nown = 0, nloc = 0, nvar = 0;
  std::vector<PetscReal> S;     // nloc * nvar packed state (ghost positions already shifted)
  std::vector<PetscReal> q;     // nloc * kNq density-pass quantities (see enum Q)
  std::vector<PetscReal> curlv; // nown |curl v| (for the Cullen-Dehnen limiter)
  std::vector<PetscReal> B;     // nloc * 3 magnetic field where it is not a state slot (potentials, B/rho)
  PetscInt iBS = -1;            // >= 0: B_i is the state slot S[i * nvar + iBS] (direct B), and B stays empty
  std::vector<PetscReal> psi;   // nloc cleaning field psi in physical units (MHD with cleaning)
  std::vector<PetscReal> prate; // nown * 4 ideal rates of the potential slots (A' and div A, or alpha', beta')
  std::vector<PetscReal> kb;    // nloc * 2 individual time steps: the bin k and the step just completed (0: inactive)
  std::vector<PetscReal> vpx;   // nloc * nvpx what the force of a vector potential needs of each neighbour (mhd/potentials.cpp)
  PetscInt nvpx = 0;
  PetscReal ch = 0;             // cleaning wave speed of this evaluation
  PetscReal sigma_clean = 0;    // psi decay constant: tau = h/(sigma_clean c_h)
  const PetscReal *BBase() const { return iBS >= 0 ? S.data() + iBS : B.data(); }
  PetscInt BStride() const { return iBS >= 0 ? nvar : 3; }
  const PetscReal *Bv(PetscInt i) const { return BBase() + i * BStride(); }
  const PetscReal *X(PetscInt i) const { return &S[i * nvar]; }
  PetscReal Q(PetscInt i, int k) const { return q[i * kNq + k]; }
  PetscReal &Q(PetscInt i, int k) { return q[i * kNq + k]; }
};

}  // namespace spmhd
