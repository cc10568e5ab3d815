// HDF5 helpers shared by the snapshot I/O (snapshot.cpp) and the SWIFT-layout initial-condition
// reader (swift_ic.cpp): an owning identifier, the error silencer, the error macro, the even row
// split of a dataset over the ranks, and collective open / row reads that name the file on error.
#pragma once
#include <hdf5.h>
#include <petscsys.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <type_traits>

#if !defined(H5_HAVE_PARALLEL)
#error "spmhd snapshot I/O needs a parallel (MPI) build of HDF5"
#endif

namespace spmhd::io {

static_assert(std::is_same<PetscReal, double>::value || std::is_same<PetscReal, float>::value,
              "PetscReal must be float or double");

// Turn a negative HDF5 return into a PETSc error that names the file and the operation.
#define SPMHD_H5CALL(comm, errcode, expr, file, ...)                                                                  \
  do {                                                                                                                 \
    if ((expr) < 0) {                                                                                                  \
      char spmhd_h5_what_[512];                                                                                        \
      std::snprintf(spmhd_h5_what_, sizeof spmhd_h5_what_, __VA_ARGS__);                                               \
      SETERRQ((comm), (errcode), "HDF5 error in file %s: %s", (file).c_str(), spmhd_h5_what_);                         \
    }                                                                                                                  \
  } while (0)

// Owns one HDF5 identifier and closes it with the matching H5?close on scope exit.
class H5Id {
public:
  using Closer = herr_t (*)(hid_t);
  H5Id() = default;
  H5Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  H5Id(const H5Id &) = delete;
  H5Id &operator=(const H5Id &) = delete;
  H5Id(H5Id &&o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  H5Id &operator=(H5Id &&o) noexcept {
    if (this != &o) {
      (void)Close();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  ~H5Id() { (void)Close(); }
  hid_t get() const { return id_; }
  herr_t Close() {
    herr_t e = 0;
    if (id_ >= 0 && closer_) e = closer_(id_);
    id_ = H5I_INVALID_HID;
    return e;
  }

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Silences HDF5's automatic error-stack printing for its lifetime (the caller reports errors itself).
class H5ErrorSilencer {
public:
  H5ErrorSilencer() {
    if (H5Eget_auto2(H5E_DEFAULT, &func_, &data_) >= 0) saved_ = true;
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  H5ErrorSilencer(const H5ErrorSilencer &) = delete;
  H5ErrorSilencer &operator=(const H5ErrorSilencer &) = delete;
  ~H5ErrorSilencer() {
    if (saved_) (void)H5Eset_auto2(H5E_DEFAULT, func_, data_);
  }

private:
  H5E_auto2_t func_ = nullptr;
  void *data_ = nullptr;
  bool saved_ = false;
};

inline hid_t RealMemType() { return sizeof(PetscReal) == sizeof(double) ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT; }

// Even block distribution of n rows over size ranks: the first n % size ranks get one extra row.
inline void BlockRange(PetscInt64 n, int size, int rank, PetscInt64 *start, PetscInt64 *count) {
  const PetscInt64 q = n / size, r = n % size;
  *count = q + (rank < r ? 1 : 0);
  *start = rank * q + std::min<PetscInt64>(rank, r);
}

inline int BlockOwner(PetscInt64 g, PetscInt64 n, int size) {
  const PetscInt64 q = n / size, r = n % size;
  if (g < r * (q + 1)) return (int)(g / (q + 1));
  return (int)(r + (g - r * (q + 1)) / q); // here q > 0 because g < n
}

// Opens loc/name if it exists and is an object of type `want`; *found tells whether it was.
PetscErrorCode OpenIfType(MPI_Comm comm, const std::string &path, hid_t loc, const std::string &name, H5I_type_t want,
                          H5Id *obj, PetscBool *found);
// Reads rows [start, start+count) of an N x ncomp (or N) dataset collectively into buf.
PetscErrorCode ReadRows(MPI_Comm comm, const std::string &path, hid_t dset, const std::string &dname, hid_t memtype,
                        int ncomp, PetscInt64 start, PetscInt64 count, void *buf, hid_t dxpl);
// Opens an existing HDF5 file read-only with the MPI-IO driver (collective). what names the file in
// the messages ("Snapshot file", "-ic_file"): missing, not a regular file, not HDF5 or unreadable.
PetscErrorCode OpenForReading(MPI_Comm comm, const std::string &path, const char *what, H5Id *file);

} // namespace spmhd::io
