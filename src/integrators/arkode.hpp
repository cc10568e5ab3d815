// SUNDIALS ARKODE (ARKStep) as the integrator family -integrator arkode, on NVECTOR_PETSC views
// of the packed swarm state:
//   -arkode_mode explicit : ERK on the whole SPMHD RHS (-arkode_erk_table),
//                imex     : the Ohmic diffusion eta Laplacian(B) implicit (fi), the rest explicit (fe),
//                           as an additive Runge-Kutta pair (-arkode_imex_table),
//                implicit : DIRK on the whole RHS (-arkode_dirk_table), Newton iterations whose
//                           linear solves use the Ohmic part of the Jacobian (a modified Newton).
// The implicit linear systems (I - gamma J) x = b go to the project's KSP (GMRES + hypre
// BoomerAMG, -resist_ prefix) through a matrix-embedded SUNLinearSolver. Adaptive error control
// uses ARKODE's controller (-arkode_rtol, -arkode_atol) with the CFL step as the maximum step, or
// -arkode_fixed_step takes the CFL step. After each migration (particles re-ordered) the
// integrator is told of the new vector with ARKStepResize (also after the state changed outside it:
// the split Ohmic substep, the kinematic velocities, the smoothing).
#pragma once
// PETSc first: it includes mpi.h without the (deprecated) MPI C++ bindings.
#include <petscvec.h>
#include <arkode/arkode_arkstep.h>
#include <nvector/nvector_petsc.h>

#include <string>

namespace spmhd {

class Rhs;
class ResistIntegration;

class ArkodeIntegrator {
 public:
  enum class Mode { Explicit, Imex, Implicit };
  ArkodeIntegrator(Rhs *rhs, ResistIntegration *resist) : rhs_(rhs), resist_(resist) {}
  ArkodeIntegrator(const ArkodeIntegrator &) = delete;
  ArkodeIntegrator &operator=(const ArkodeIntegrator &) = delete;
  ~ArkodeIntegrator();
  // Reads -arkode_* (validates table names, tolerances).
  PetscErrorCode SetFromOptions(MPI_Comm comm, const char *prefix);
  Mode GetMode() const { return mode_; }
  // One internal ARKODE step from t on the state U with step at most dt_max, not past t_stop;
  // *t_new is the time reached.
  PetscErrorCode Step(Vec U, PetscReal t, PetscReal dt_max, PetscReal t_stop, PetscReal *t_new);
  PetscErrorCode PrintStats(MPI_Comm comm) const;
  long NumRhsExplicit() const;
  long NumRhsImplicit() const;
  // The swarm state was re-ordered or changed outside ARKODE since the last step.
  void NoteReordered() { reordered_ = true; }

 private:
  PetscErrorCode Create(N_Vector y, PetscReal t);
  static int Fe(realtype t, N_Vector y, N_Vector ydot, void *ctx);
  static int Fi(realtype t, N_Vector y, N_Vector ydot, void *ctx);
  static int LsSolve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, realtype tol);

  Rhs *rhs_;
  ResistIntegration *resist_;
  Mode mode_ = Mode::Explicit;
  std::string erk_table_ = "ARKODE_ZONNEVELD_5_3_4", dirk_table_ = "ARKODE_SDIRK_5_3_4";
  std::string imex_erk_, imex_dirk_;  // the pair of -arkode_imex_table
  PetscReal rtol_ = 1e-6, atol_ = 1e-8;
  PetscBool fixed_step_ = PETSC_FALSE, linear_ = PETSC_TRUE;
  MPI_Comm comm_ = MPI_COMM_NULL;
  SUNContext sunctx_ = nullptr;
  void *mem_ = nullptr;          // ARKStep memory
  SUNLinearSolver ls_ = nullptr;
  PetscInt nlocal_ = -1;         // local vector length ARKODE's vectors have
  bool reordered_ = false;
  PetscErrorCode cb_err_ = 0;    // PETSc error of the last failed callback
};

}  // namespace spmhd
