// What of PETSc TS the spmhd step loop supports. The loop (Sim::StepTS) calls TSStep with its own
// time, step size and step count, so the TSSolve options it would override are refused with a
// pointer to the spmhd option that does the job; TS types that need a Jacobian of the SPH
// right-hand side (which spmhd does not provide) are refused with the list of types that work.
#pragma once
#include <petscts.h>

namespace spmhd {

// -PREFIXts_max_steps, _max_time, _init_time, _dt, _time_span, _exact_final_time, _monitor*.
PetscErrorCode TSRefuseLoopOptions(MPI_Comm comm, const char *prefix);
// ts's type must be euler, rk, ssp or leapfrog, or arkimex when imex (the resistive IMEX split:
// eta Laplacian(B) as the IFunction with its assembled Jacobian).
PetscErrorCode TSCheckType(TS ts, PetscBool imex);

}  // namespace spmhd
