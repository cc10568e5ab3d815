// Public API of the spmhd module for drivers and coupling codes.
//
//   Spmhd s;  SpmhdCreate(PETSC_COMM_WORLD, &s);  SpmhdSetFromOptions(s);  SpmhdSetUp(s);
//   SpmhdRun(s);            // or drive it yourself with SpmhdComputeRHS on the state Vec
//   SpmhdDestroy(&s);
//
// The integrated per-particle state is one packed PETSC_REAL swarm field ("state"); the Vec from
// SpmhdCreateStateVec is a zero-copy view of it and must be destroyed before particles migrate.
#pragma once
#include <petscdmswarm.h>
#include <petscts.h>

typedef struct _p_Spmhd *Spmhd;

// Per-particle external rates added after the SPH RHS (e.g. a gravitational acceleration):
// n owned particles, nvar reals each; slots ix (position, 3) and iv (velocity, 3).
typedef PetscErrorCode (*SpmhdExternalRates)(void *ctx, PetscInt n, PetscInt nvar, PetscInt ix, PetscInt iv,
                                             const PetscReal *state, const PetscReal *mass, PetscReal *rates);

PetscErrorCode SpmhdCreate(MPI_Comm comm, Spmhd *s);
PetscErrorCode SpmhdSetFromOptions(Spmhd s);   // reads every option (-setup, -sph_*, -ts_*, ...)
PetscErrorCode SpmhdSetUp(Spmhd s);            // builds the particles from -setup or -restart
PetscErrorCode SpmhdRun(Spmhd s);              // integrates to -t_final with output
PetscErrorCode SpmhdGetSwarm(Spmhd s, DM *swarm);
PetscErrorCode SpmhdGetTS(Spmhd s, TS *ts);
PetscErrorCode SpmhdCreateStateVec(Spmhd s, Vec *U);
PetscErrorCode SpmhdDestroyStateVec(Spmhd s, Vec *U);
PetscErrorCode SpmhdComputeRHS(Spmhd s, Vec U, Vec F);  // F = d(state)/dt for the packed state U
PetscErrorCode SpmhdSetExternalRates(Spmhd s, SpmhdExternalRates f, void *ctx);
PetscErrorCode SpmhdGetStepInfo(Spmhd s, PetscInt *steps, PetscInt64 *rhs_evals, PetscReal *time);
PetscErrorCode SpmhdDestroy(Spmhd *s);
