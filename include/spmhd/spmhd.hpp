// Public API of the spmhd module for drivers and coupling codes (docs/coupling.md).
//
//   Spmhd s;
//   SpmhdCreate(comm, &s);
//   SpmhdSetOptionsPrefix(s, "hydro_");   // optional: the module then reads -hydro_setup, -hydro_ts_type, ...
//   SpmhdSetParticles(s, &p);             // optional: the caller's particles instead of -setup
//   SpmhdSetFromOptions(s);               // every option of the module, its TS, DMDA and DMSwarm
//   SpmhdSetUp(s);                        // the particles of -setup, SpmhdSetParticles or -restart
//   SpmhdCheckUnusedOptions(s);           // a misspelled or unread option is an error
//   SpmhdRun(s);                          // either: integrate to -t_final with snapshots and diagnostics
//   for (...) SpmhdStep(s, dt);           // or: drive the steps (the module's TS or one given by SpmhdSetUpTS)
//   SpmhdDestroy(&s);
//
// Particles live in a DMSwarm (SpmhdGetSwarm) with the PETSC_REAL fields "state" (the packed
// integrated state, SpmhdStateLayout.nvar reals per particle), "mass" and "rate" (the last RHS,
// nvar reals), the PETSC_INT64 field "gid" (global particle id) and the PETSC_INT field "flag"
// (1: fixed boundary particle). The state Vec of SpmhdCreateStateVec is a zero-copy view of
// "state": owned particles only, in the swarm's local order, nvar consecutive reals each.
// Particles migrate between ranks (and are reordered) after every SpmhdStep: take the Vec and
// any swarm field afresh after each step.
#pragma once
#include <petscdmswarm.h>
#include <petscts.h>

typedef struct _p_Spmhd *Spmhd;

// Which slots of a particle's nvar packed reals hold what; -1 marks a quantity that the active
// schemes do not integrate.
typedef struct {
  PetscInt nvar;    // reals per particle
  PetscInt ix, iv;  // position and velocity, 3 components each (always present)
  PetscInt iu;      // specific internal energy (-eos_type adiabatic)
  PetscInt ialpha;  // viscosity parameter (-av_switch mm97)
  PetscInt iB;      // magnetic field B, or B/rho with -mhd_induction b_over_rho, 3 components
  PetscInt ipsi;    // div B cleaning field (-mhd_cleaning)
  PetscInt iA;      // periodic part of the vector potential, 3 components (-mhd_formulation vector_potential)
  PetscInt iphi;    // its pseudo-Lorenz gauge scalar (-mhd_vp_gauge pseudo_lorenz)
  PetscInt iealpha, iebeta;  // periodic parts of the Euler potentials (-mhd_formulation euler_potentials)
} SpmhdStateLayout;

// External rates, called on every RHS evaluation (SpmhdComputeRHS and every stage of every TS
// type, leapfrog included) after the SPH rates are computed at time t: n owned particles with
// state and rates (nvar reals each, layout lay) and mass; the callback adds its terms to rates,
// e.g. rates[p*nvar + lay->iv + d] += g[d] (acceleration) or rates[p*nvar + lay->iu] += q
// (heating, specific energy per time). Fixed boundary particles keep their prescribed motion
// whatever the callback writes for them.
typedef PetscErrorCode (*SpmhdExternalRates)(void *ctx, PetscReal t, PetscInt n, const SpmhdStateLayout *lay,
                                             const PetscReal *state, const PetscReal *mass, PetscReal *rates);

// The caller's own particles in a periodic box (-setup caller): each rank gives any share, migration
// sorts them. dim is the default dimension (-dim overrides; axes >= dim are inactive, coordinate 0).
// id: n distinct integers over all ranks forming one contiguous range (spmhd's id is id minus its
// minimum), or NULL on every rank: rank offset plus index. h is the starting guess of the smoothing
// length (the density pass iterates it). B: the field of -mhd_formulation b; A: the periodic vector
// potential of -mhd_formulation vector_potential (B = curl A); either turns -mhd on. NULL: absent
// (B and A may be NULL on ranks with n = 0). gamma from -eos_gamma (5/3), t_final from -t_final (0).
typedef struct {
  PetscInt dim;                // 1, 2 or 3
  PetscReal lo[3], hi[3];      // the box [lo, hi) along the first dim axes
  PetscInt n;                  // particles given by this rank
  const PetscInt64 *id;        // n, or NULL
  const PetscReal *x, *v;      // 3 n each (x y z per particle)
  const PetscReal *m, *u, *h;  // n each: mass, specific internal energy, smoothing length
  const PetscReal *B, *A;      // 3 n each, or NULL
} SpmhdParticles;

PetscErrorCode SpmhdCreate(MPI_Comm comm, Spmhd *s);       // the module on comm (any communicator)
PetscErrorCode SpmhdSetOptionsPrefix(Spmhd s, const char prefix[]);  // before SpmhdSetFromOptions
// Copies the caller's particles (collective on the module's communicator when SpmhdSetUp runs);
// call before SpmhdSetFromOptions. The module's -setup is then caller.
PetscErrorCode SpmhdSetParticles(Spmhd s, const SpmhdParticles *p);
PetscErrorCode SpmhdSetFromOptions(Spmhd s);   // reads every option (-setup, -sph_*, -ts_*, ...)
PetscErrorCode SpmhdSetUp(Spmhd s);            // builds the particles from -setup or -restart
PetscErrorCode SpmhdRun(Spmhd s);              // integrates to -t_final with output
// Every option in the database that nothing has read is an error naming it and the nearest known
// option of s (-options_allow_unused: a warning). Call after SpmhdSetUp and after the caller has
// read its own options; object viewers (-ts_view, -ksp_view, ...) read later are not reported.
// With -help it lists -options_allow_unused and checks nothing.
PetscErrorCode SpmhdCheckUnusedOptions(Spmhd s);
PetscErrorCode SpmhdGetSwarm(Spmhd s, DM *swarm);  // borrowed; valid until SpmhdDestroy
PetscErrorCode SpmhdGetTS(Spmhd s, TS *ts);        // the TS the module steps with (borrowed)
PetscErrorCode SpmhdGetStateLayout(Spmhd s, SpmhdStateLayout *lay);  // after SpmhdSetFromOptions
// Zero-copy view of the swarm field "state"; destroy it (SpmhdDestroyStateVec) before the next step.
PetscErrorCode SpmhdCreateStateVec(Spmhd s, Vec *U);
PetscErrorCode SpmhdDestroyStateVec(Spmhd s, Vec *U);
// F = d(state)/dt at time t for a packed state U with the current particles' local layout (the
// view of SpmhdCreateStateVec or any Vec of the same local size): SPH rates plus external rates.
// The halo is rebuilt from U, so U may hold other positions than the swarm's (e.g. a stage of the
// caller's own integrator within one step).
PetscErrorCode SpmhdComputeRHS(Spmhd s, PetscReal t, Vec U, Vec F);
PetscErrorCode SpmhdSetExternalRates(Spmhd s, SpmhdExternalRates f, void *ctx);  // f = NULL: none
// Spatially varying Ohmic resistivity: f fills eta[i] >= 0 for n owned particles at positions
// x[3 i .. 3 i + 2] at every RHS evaluation (replaces the constant -mhd_eta). Call after
// SpmhdSetFromOptions; the scheme (-mhd_eta_implicit, integrator) applies as for -mhd_eta.
typedef PetscErrorCode (*SpmhdResistivity)(void *ctx, PetscInt n, const PetscReal *x, PetscReal *eta);
PetscErrorCode SpmhdSetResistivity(Spmhd s, SpmhdResistivity f, void *ctx);
// Integrate with ts (created by the caller, any explicit type, configured as the caller likes)
// instead of the module's own TS: attaches the module's RHS function to ts and keeps a reference.
// SpmhdStep then calls TSStep on it; the module sets its solution, time and step size each step
// and resets it when particles migrate. Call after SpmhdSetFromOptions.
PetscErrorCode SpmhdSetUpTS(Spmhd s, TS ts);
// One step of size dt (dt <= 0: the module's stable step, SpmhdGetTimeStep) from the current
// time, then the switch update, particle migration and halo rebuild.
PetscErrorCode SpmhdStep(Spmhd s, PetscReal dt);
// Largest stable step (Courant and force criteria) from the last step's RHS evaluations (before
// the first step: from the initial state). Call after SpmhdSetUp.
PetscErrorCode SpmhdGetTimeStep(Spmhd s, PetscReal *dt);
PetscErrorCode SpmhdGetStepInfo(Spmhd s, PetscInt *steps, PetscInt64 *rhs_evals, PetscReal *time);
// Snapshot of the current state to path (the layout of the snap_NNNNN.h5 files, with its .xmf
// beside it; a restart file). Collective. After SpmhdSetUp.
PetscErrorCode SpmhdWriteSnapshot(Spmhd s, const char path[]);
// The signal (SIGTERM, SIGINT) that made the last SpmhdRun end early with a restart snapshot
// (its error is PETSC_ERR_SIG); 0 when none did (-max_walltime also ends with PETSC_ERR_SIG).
PetscErrorCode SpmhdGetStopSignal(Spmhd s, int *signum);
PetscErrorCode SpmhdDestroy(Spmhd *s);
