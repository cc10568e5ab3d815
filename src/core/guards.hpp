// Scoped owners for the Get/Restore and Create/Destroy pairs of the core, so that an error that
// PetscCall returns early from releases what the function holds (a coupling code that catches an
// error and goes on loses no memory). The destructors ignore errors (there is no way to report
// one from a destructor); the explicit Restore/Destroy calls report theirs.
#pragma once
#include <petscdmswarm.h>
#include <petscvec.h>

#include <utility>

namespace spmhd {

// Zero-copy Vec over one swarm field: the field's own array, held (DMSwarmGetField) while the Vec
// lives. DMSwarmCreateGlobalVectorFromField in PETSc 3.18 would also allocate an array of its own
// under the placed one: a full copy's worth of memory per Vec, every step.
class SwarmFieldVec {
 public:
  SwarmFieldVec() = default;
  SwarmFieldVec(const SwarmFieldVec &) = delete;
  SwarmFieldVec &operator=(const SwarmFieldVec &) = delete;
  ~SwarmFieldVec() { (void)Destroy(); }
  PetscErrorCode Create(DM dm, const char *name) {
    PetscFunctionBegin;
    PetscCall(Destroy());
    PetscInt n, bs;
    PetscDataType type;
    PetscCall(DMSwarmGetLocalSize(dm, &n));
    PetscCall(DMSwarmGetField(dm, name, &bs, &type, (void **)&array_));
    dm_ = dm;
    name_ = name;
    PetscCheck(type == PETSC_REAL, PetscObjectComm((PetscObject)dm), PETSC_ERR_SUP, "swarm field %s is not real", name);
    PetscCall(VecCreateMPIWithArray(PetscObjectComm((PetscObject)dm), bs, n * bs, PETSC_DECIDE, array_, &v_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Destroy() {
    PetscFunctionBegin;
    PetscCall(VecDestroy(&v_));
    if (array_) PetscCall(DMSwarmRestoreField(dm_, name_, nullptr, nullptr, (void **)&array_));
    array_ = nullptr;
    PetscFunctionReturn(0);
  }
  operator Vec() const { return v_; }
  Vec get() const { return v_; }

 private:
  DM dm_ = nullptr;
  const char *name_ = nullptr;
  PetscScalar *array_ = nullptr;
  Vec v_ = nullptr;
};

// An owned Vec (VecDuplicate / VecDestroy).
class OwnedVec {
 public:
  OwnedVec() = default;
  OwnedVec(const OwnedVec &) = delete;
  OwnedVec &operator=(const OwnedVec &) = delete;
  ~OwnedVec() {
    if (v_) (void)VecDestroy(&v_);
  }
  PetscErrorCode Duplicate(Vec w) {
    PetscFunctionBegin;
    PetscCall(VecDestroy(&v_));
    PetscCall(VecDuplicate(w, &v_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Destroy() {
    PetscFunctionBegin;
    PetscCall(VecDestroy(&v_));
    PetscFunctionReturn(0);
  }
  operator Vec() const { return v_; }

 private:
  Vec v_ = nullptr;
};

// VecGetArray / VecRestoreArray.
class VecArray {
 public:
  VecArray() = default;
  VecArray(const VecArray &) = delete;
  VecArray &operator=(const VecArray &) = delete;
  ~VecArray() {
    if (a_) (void)VecRestoreArray(v_, &a_);
  }
  PetscErrorCode Get(Vec v) {
    PetscFunctionBegin;
    PetscCall(Restore());
    v_ = v;
    PetscCall(VecGetArray(v, &a_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Restore() {
    PetscFunctionBegin;
    if (a_) PetscCall(VecRestoreArray(v_, &a_));
    a_ = nullptr;
    PetscFunctionReturn(0);
  }
  PetscScalar *data() const { return a_; }
  PetscScalar &operator[](PetscInt i) const { return a_[i]; }

 private:
  Vec v_ = nullptr;
  PetscScalar *a_ = nullptr;
};

// VecGetArrayRead / VecRestoreArrayRead.
class VecArrayRead {
 public:
  VecArrayRead() = default;
  VecArrayRead(const VecArrayRead &) = delete;
  VecArrayRead &operator=(const VecArrayRead &) = delete;
  ~VecArrayRead() {
    if (a_) (void)VecRestoreArrayRead(v_, &a_);
  }
  PetscErrorCode Get(Vec v) {
    PetscFunctionBegin;
    PetscCall(Restore());
    v_ = v;
    PetscCall(VecGetArrayRead(v, &a_));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Restore() {
    PetscFunctionBegin;
    if (a_) PetscCall(VecRestoreArrayRead(v_, &a_));
    a_ = nullptr;
    PetscFunctionReturn(0);
  }
  const PetscScalar *data() const { return a_; }
  const PetscScalar &operator[](PetscInt i) const { return a_[i]; }

 private:
  Vec v_ = nullptr;
  const PetscScalar *a_ = nullptr;
};

// Runs a release action when the scope ends unless Dismiss()ed (handles of other libraries).
template <class F>
class ScopeExit {
 public:
  explicit ScopeExit(F f) : f_(std::move(f)) {}
  ScopeExit(const ScopeExit &) = delete;
  ScopeExit &operator=(const ScopeExit &) = delete;
  ~ScopeExit() {
    if (armed_) f_();
  }
  void Dismiss() { armed_ = false; }

 private:
  F f_;
  bool armed_ = true;
};

}  // namespace spmhd
