// Particles in a DMSwarm whose cell DM is a DMDA background grid. The DMDA cells (no smaller
// than the kernel support at the largest initial h) carry the domain decomposition: a rank owns
// the particles inside its block of cells. Migration wraps periodic coordinates itself (3.18's
// DMSwarmMigrate does not), writes the destination rank, migrates, checks the global count and
// sorts each rank's particles by (cell, global id) for locality and bit-reproducible runs.
#pragma once
#include <petscdmda.h>
#include <petscdmswarm.h>

#include <array>
#include <vector>

#include "core/context.hpp"

namespace spmhd {

// Names of the swarm fields every particle carries.
namespace fields {
inline constexpr const char *kState = "state";  // packed integrated state (nvar reals)
inline constexpr const char *kGid = "gid";      // global particle id (int64)
inline constexpr const char *kMass = "mass";
inline constexpr const char *kFlag = "flag";    // 1: fixed boundary particle
inline constexpr const char *kAux = "aux";      // persistent non-integrated values (enum Aux)
inline constexpr const char *kRate = "rate";    // d(state)/dt of the last step (leapfrog)
}  // namespace fields

// Scoped access to one swarm field: Get, use, Restore; the destructor restores on error paths.
template <class T>
class SwarmField {
 public:
  SwarmField() = default;
  SwarmField(const SwarmField &) = delete;
  SwarmField &operator=(const SwarmField &) = delete;
  ~SwarmField() {
    if (data_) (void)DMSwarmRestoreField(dm_, name_, nullptr, nullptr, (void **)&data_);
  }
  PetscErrorCode Get(DM dm, const char *name) {
    PetscFunctionBegin;
    dm_ = dm;
    name_ = name;
    PetscCall(DMSwarmGetField(dm, name, nullptr, nullptr, (void **)&data_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Restore() {
    PetscFunctionBegin;
    if (data_) PetscCall(DMSwarmRestoreField(dm_, name_, nullptr, nullptr, (void **)&data_));
    data_ = nullptr;
    PetscFunctionReturn(0);
  }
  T *data() const { return data_; }
  T &operator[](PetscInt i) const { return data_[i]; }

 private:
  DM dm_ = nullptr;
  const char *name_ = nullptr;
  T *data_ = nullptr;
};

class ParticleStore {
 public:
  ParticleStore() = default;
  ParticleStore(const ParticleStore &) = delete;
  ParticleStore &operator=(const ParticleStore &) = delete;
  ~ParticleStore();

  // grid_lo/hi: the box the DMDA covers (domain plus boundary layers on non-periodic axes);
  // prefix: options prefix of the DMDA and the DMSwarm (nullptr: none).
  PetscErrorCode Create(MPI_Comm comm, const Domain &dom, const std::array<PetscReal, 3> &grid_lo,
                        const std::array<PetscReal, 3> &grid_hi, PetscReal cell_min, PetscInt nvar, PetscInt naux,
                        const char *prefix);
  PetscErrorCode Destroy();

  // Appends n particles on this rank (any rank: Migrate sends them home).
  PetscErrorCode Add(PetscInt n, const PetscReal *state, const PetscInt64 *gid, const PetscReal *m,
                     const PetscInt *flag, const PetscReal *aux);
  PetscErrorCode Migrate(PetscBool *sizes_changed);
  PetscErrorCode LocalSize(PetscInt *n) const;
  PetscInt64 GlobalCount() const { return nglobal_; }

  PetscMPIInt OwnerRank(const PetscReal x[3]) const;
  // x into the periodic box [lo, hi) on its periodic axes (what the migration does); true if it moved.
  bool WrapPosition(PetscReal x[3]) const;
  // Box owned by rank r (in the grid box coordinates); inactive axes span everything.
  void RankBox(PetscMPIInt r, PetscReal lo[3], PetscReal hi[3]) const;
  PetscMPIInt Size() const { return size_; }
  PetscMPIInt Rank() const { return rank_; }
  const Domain &Dom() const { return dom_; }
  PetscReal CellSize(int d) const { return dx_[d]; }
  PetscInt NumCells(int d) const { return M_[d]; }

  DM swarm = nullptr;
  DM da = nullptr;
  PetscInt nvar = 0, naux = 0;  // reals per particle of the fields "state" and "aux"

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  PetscMPIInt rank_ = 0, size_ = 1;
  Domain dom_;
  std::array<PetscReal, 3> glo_{}, ghi_{}, dx_{{1, 1, 1}}, order_dx_{{1, 1, 1}};
  std::array<PetscInt, 3> M_{{1, 1, 1}}, order_M_{{1, 1, 1}}, procs_{{1, 1, 1}};
  std::array<std::vector<PetscInt>, 3> cell_to_proc_, proc_start_;
  PetscInt64 nglobal_ = 0;
  PetscErrorCode WrapAndAssign();
  // Local particles in Z order of a grid 4 times finer than the cells (then by id): neighbours close in memory.
  PetscErrorCode SortZOrder();
};

}  // namespace spmhd
