// The implicit Ohmic paths: which one a run takes (ResistScheme, from -mhd_eta_implicit and the
// integrator), the implicit part G(U) = eta Laplacian(B) alone, the assembled a I - b L, the TS
// ARKIMEX IFunction/IJacobian, and the -mhd_eta_split substep after an explicit step. Owns the
// resistive KSP (-resist_ prefix) and the TS Jacobian.
#pragma once
#include <petscts.h>

#include <string>
#include <vector>

#include "core/model.hpp"
#include "resistivity/ohmic.hpp"
#include "resistivity/resist_solver.hpp"
#include "rhs/rhs.hpp"

namespace spmhd {

class ResistIntegration {
 public:
  ResistIntegration(Model &m, Rhs &rhs) : m_(m), par_(m.par), lay_(m.lay), rhs_(rhs) {}
  ResistIntegration(const ResistIntegration &) = delete;
  ResistIntegration &operator=(const ResistIntegration &) = delete;
  ~ResistIntegration();

  // Chooses the scheme for the integrator in use: ts (the TS, any type) or ARKODE in `ark_mode`
  // (0 explicit, 1 imex, 2 implicit; < 0 without ARKODE); configures the TS's SNES for TS IMEX.
  PetscErrorCode Choose(TS ts, int ark_mode);
  const ResistScheme &Scheme() const { return rs_; }
  // TS ARKIMEX: F(t, U, Udot) = Udot - eta Laplacian(B) with its Jacobian shift I - L.
  PetscErrorCode AttachIFunction(TS ts);
  // The TS Jacobian sized for the state U (its local size follows the particles).
  PetscErrorCode SizeJacobian(TS ts, Vec U);
  // G = eta Laplacian(B) alone (the implicit part; zero outside the field slot), at the state U.
  PetscErrorCode ResidualRHS(Vec U, Vec G);
  // A = a I - b L assembled at the state U.
  PetscErrorCode Assemble(Vec U, PetscReal a, PetscReal b, Mat A);
  // -mhd_eta_split substep of length dt on the swarm state.
  PetscErrorCode Substep(PetscReal dt);
  ResistSolver &Solver() { return solver_; }

 private:
  Model &m_;
  const Params &par_;
  const StateLayout &lay_;
  Rhs &rhs_;
  ResistScheme rs_;
  ResistSolver solver_;
  std::string prefix_ = "resist_";  // options prefix of the resistive KSP (module prefix + resist_)
  Mat Jts_ = nullptr;               // TS IJacobian (IMEX path)
  std::vector<PetscReal> gbase_, Bnew_, du_;
};

}  // namespace spmhd
