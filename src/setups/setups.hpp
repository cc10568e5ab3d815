// Initial conditions, registered by name in a PetscFunctionList and chosen with -setup NAME.
// Each setup is called twice: Phase::Defaults (read its own options, give defaults for gamma,
// t_final and the domain) and Phase::Build (make this rank's share of the particles).
#pragma once
#include <petscsys.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <initializer_list>
#include <vector>

#include "core/sim.hpp"

namespace spmhd {

// Particles made outside spmhd (src/setups/external.cpp): the SWIFT-layout file of -setup file, or
// the arrays a coupling code hands over with SpmhdSetParticles (-setup caller). This rank's share,
// any distribution over the ranks; x, v, B, A hold 3 values per particle.
struct ExternalParticles {
  std::string source;               // names the origin in messages: "-ic_file F" or "SpmhdSetParticles"
  PetscBool file = PETSC_FALSE;     // messages name the SWIFT datasets (file) or the SpmhdParticles members
  PetscInt dim = 3;                 // default dimension (-dim overrides)
  std::array<PetscReal, 3> lo{{0, 0, 0}}, hi{{1, 1, 1}};  // periodic box along the first dim axes
  PetscBool has_id = PETSC_FALSE, has_B = PETSC_FALSE, has_A = PETSC_FALSE;
  std::vector<PetscInt64> id;       // any unique integers forming a contiguous range (shifted to start at 0)
  std::vector<PetscReal> x, v, m, u, h, B, A;
  PetscInt Count() const { return (PetscInt)m.size(); }
};

struct SetupContext {
  enum class Phase { Defaults, Build } phase = Phase::Defaults;
  MPI_Comm comm = MPI_COMM_WORLD;
  const char *prefix = nullptr;
  Params *par = nullptr;          // dim, kernel, hfact as chosen (Build); dim default may be set (Defaults)
  InitialConditions *ic = nullptr;
  PetscBool dim_set = PETSC_FALSE; // the user gave -dim
  const ExternalParticles *external = nullptr;  // particles handed over by SpmhdSetParticles (-setup caller)
  PetscInt nvar = 0;               // state reals per particle (for the resource guard)
  PetscReal max_memory = 0;        // -max_memory in bytes (0: the memory available)
};
using SetupFn = PetscErrorCode (*)(SetupContext *);

PetscErrorCode SetupRegisterAll();
PetscErrorCode SetupFind(const char *name, SetupFn *fn);
PetscFunctionList SetupList();
// Every registered setup (for -help, which lists each setup's options).
const std::vector<SetupFn> &SetupAll();
PetscErrorCode SetupFinalize();

// Helpers shared by the setups.
// Records the setup's gamma, t_final and whether it has a field; in the Defaults phase also sets
// the default dimension (unless -dim was given) and returns true (the setup then returns).
inline bool SetupDefaults(SetupContext *sc, PetscReal gamma, PetscReal t_final, PetscBool mhd, PetscInt dim) {
  sc->ic->gamma = gamma;
  sc->ic->t_final = t_final;
  sc->ic->mhd = mhd;
  if (sc->phase != SetupContext::Phase::Defaults) return false;
  if (!sc->dim_set) sc->par->dim = dim;
  return true;
}
// Resource guard (guard.cpp), for a setup's Build phase before it allocates: N particles (N < 0:
// the count overflowed) must fit PETSc's indices and their MemoryEstimate the memory available on
// the ranks' nodes or -max_memory; the error names options, the count and the estimate.
PetscErrorCode SetupGuard(SetupContext *sc, const char *options, PetscInt64 N);
// Product and sum of counts in 64 bits, -1 on overflow (or when an input is -1 or negative).
PetscInt64 CountProduct(std::initializer_list<PetscInt64> factors);
PetscInt64 CountSum(PetscInt64 a, PetscInt64 b);
// Bytes a run of N particles with nvar state reals needs on nranks ranks (all ranks together).
double MemoryEstimate(const Params &par, PetscInt nvar, PetscInt64 N, PetscMPIInt nranks);
// Cubic (or, with close_packed, hexagonal/fcc-like staggered) lattice of n[d] points filling
// [lo, hi) along the first dim axes: the whole list, in id order, after SetupGuard for its size.
PetscErrorCode LatticePoints(SetupContext *sc, int dim, const PetscInt n[3], const PetscReal lo[3], const PetscReal hi[3],
                             PetscBool close_packed, std::vector<PetscReal> *x);
// Splits a global list of N items evenly: this rank's [begin, end).
void EvenSplit(MPI_Comm comm, PetscInt64 N, PetscInt64 *begin, PetscInt64 *end);

// Uniform periodic box (MHD setups): density rho on the cubic lattice of n[d] points over [lo, hi)
// along the first dim axes, equal masses, periodic in every axis (inactive axes [0, 1]); state(x, v,
// &P, B) gives each particle's velocity, pressure and magnetic field. Sets id_offset, dom, grid.
using BoxState = std::function<void(const PetscReal x[3], PetscReal v[3], PetscReal *P, PetscReal B[3])>;
// The same field as potentials, for -mhd_formulation vector_potential / euler_potentials (empty
// functions: the setup has no such representation): A(x, A') gives the periodic part A' of the vector
// potential with B = bg.Bext + curl A'; euler(x, &alpha', &beta') the periodic parts of the Euler
// potentials with grad alpha = bg.Galpha + grad alpha', grad beta = bg.Gbeta + grad beta'.
struct BoxPotentials {
  std::function<void(const PetscReal x[3], PetscReal A[3])> A;
  std::function<void(const PetscReal x[3], PetscReal *alpha, PetscReal *beta)> euler;
  PotentialBackground bg;
};
// noise: random displacement of each lattice point, in lattice spacings (HashUniform of its id);
// close_packed: LatticePoints' staggered lattice (3D: fcc, n[d] cubic cells of 4 points) instead of the cubic one.
PetscErrorCode PeriodicBoxBuild(SetupContext *sc, const PetscInt n[3], const PetscReal lo[3], const PetscReal hi[3],
                                PetscReal rho, PetscReal gamma, const BoxState &state, const BoxPotentials *pot = nullptr,
                                PetscReal noise = 0, PetscBool close_packed = PETSC_FALSE);
// Deterministic uniform random number in [-1, 1) from (id, stream): independent of rank count.
PetscReal HashUniform(uint64_t id, uint64_t stream);

// One side of a shock tube: density, pressure, velocity and (MHD tubes) magnetic field.
struct TubeState {
  PetscReal rho, P;
  PetscReal v[3], B[3];
};
// Shock tube on x in [-0.5, 0.5] with the interface at x = 0 (Sod and the MHD tubes): equal-mass
// particles, nx across the left half and a right spacing (rho_L/rho_R)^(1/dim) times the left one,
// fixed boundary particles (flag 1, two kernel supports deep) beyond x = -0.5 and 0.5 carrying the
// adjacent state. dim 1, or dim 3: a slab of ny x ny left-state layers (ny even), periodic in y and z.
// setup names the setup in error messages; with mhd each particle gets its state's B.
PetscErrorCode ShockTubeBuild(SetupContext *sc, const char *setup, PetscInt nx, PetscInt ny, const TubeState &L,
                              const TubeState &R, PetscReal gamma, PetscBool mhd);

// Defaults (Phase::Defaults) and this rank's initial conditions (Phase::Build) from external
// particles: a periodic box, ids shifted to 0..N-1, checks that name the offending array.
PetscErrorCode ExternalParticlesSetup(SetupContext *sc, const ExternalParticles &p, PetscReal t_final);

// Exact field of the circularly polarised Alfven wave of -setup alfven_wave (Toth 2000) at time t:
// wave vector at angle theta (radians) to the x axis, B_par = 1, amplitude 0.1, v = +B_perp, so
// the wave travels in -x_par at v_A = 1 (period 1).
void AlfvenExactB(PetscReal theta, PetscReal t, const PetscReal x[3], PetscReal B[3]);

}  // namespace spmhd
