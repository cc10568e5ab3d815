// Parallel HDF5 particle snapshots: WriteSnapshot redistributes rows by global id and writes every
// field collectively with hyperslabs (MPI-IO driver), in row batches moved one column at a time so
// that its buffers do not grow with the field width; ReadSnapshot reads even row blocks back, and
// WriteXdmf writes the XDMF description (Polyvertex topology) that ParaView/VisIt open.
#include "io/snapshot.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <numeric>
#include <set>
#include <system_error>
#include <type_traits>
#include <utility>

#include "io/h5util.hpp"

namespace spmhd::io {
namespace {

std::string XmlEscape(const std::string &s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
    case '&': o += "&amp;"; break;
    case '<': o += "&lt;"; break;
    case '>': o += "&gt;"; break;
    case '"': o += "&quot;"; break;
    default: o += c;
    }
  }
  return o;
}

}  // namespace

// Writes s to path through path.tmp and a rename, so a viewer never sees a half-written file.
int WriteReplacing(const std::string &path, const std::string &s) {
  const std::string tmp = path + ".tmp";
  int err = 0;
  FILE *fp = std::fopen(tmp.c_str(), "w");
  if (!fp) return errno ? errno : EIO;
  if (std::fwrite(s.data(), 1, s.size(), fp) != s.size()) err = errno ? errno : EIO;
  if (std::fclose(fp) != 0 && !err) err = errno ? errno : EIO;
  if (!err && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno ? errno : EIO;
  if (err) (void)std::remove(tmp.c_str());
  return err;
}

int CommitLocal(const std::string &tmp, const std::string &path) {
  int err = 0;
  const int fd = open(tmp.c_str(), O_RDONLY);
  if (fd < 0 || fsync(fd) != 0) err = errno ? errno : EIO;
  if (fd >= 0) (void)close(fd);
  if (!err && std::rename(tmp.c_str(), path.c_str()) != 0) err = errno ? errno : EIO;
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  const int dfd = err ? -1 : open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    (void)fsync(dfd);
    (void)close(dfd);
  }
  if (err) (void)std::remove(tmp.c_str());
  return err;
}

BackgroundCommit::~BackgroundCommit() {
  if (!worker_.joinable()) return;
  worker_.join();
  if (err_) std::fprintf(stderr, "spmhd: %s: %s\n", what_.c_str(), std::strerror(err_));
}

PetscErrorCode BackgroundCommit::Start(MPI_Comm comm, Job job) {
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCall(Wait(comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int level = MPI_THREAD_SINGLE;  // (the driver's MPI funnels threads; a code that embeds spmhd may give a single one)
  PetscCallMPI(MPI_Query_thread(&level));
  if (rank == 0 && level < MPI_THREAD_FUNNELED) err_ = job(&what_);  // no other thread allowed: the job now
  else if (rank == 0) {
    // The thread starts with every signal blocked: they stay with the main thread, where the run
    // guard takes SIGTERM and SIGINT.
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    bool started = true;
    try {
      worker_ = std::thread([this, job]() { err_ = job(&what_); });
    } catch (const std::system_error &) {
      started = false;
    }
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    if (!started) err_ = job(&what_);  // no thread to be had: the job now
  }
  PetscFunctionReturn(0);
}

PetscErrorCode BackgroundCommit::Run(MPI_Comm comm, Job job) {
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCall(Wait(comm));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) err_ = job(&what_);
  PetscCall(Wait(comm));
  PetscFunctionReturn(0);
}

PetscErrorCode BackgroundCommit::Wait(MPI_Comm comm) {
  PetscFunctionBegin;
  if (worker_.joinable()) worker_.join();
  int err = err_;
  err_ = 0;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  if (err) {  // every rank names the file
    char what[PETSC_MAX_PATH_LEN + 128] = "";
    std::snprintf(what, sizeof what, "%s", what_.c_str());
    PetscCallMPI(MPI_Bcast(what, (int)sizeof what, MPI_CHAR, 0, comm));
    SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s: %s", what, std::strerror(err));
  }
  PetscFunctionReturn(0);
}

namespace {

// ---------------------------------------------------------------------------------------------------
// Writing helpers
// ---------------------------------------------------------------------------------------------------

// CommitLocal on rank 0 after the collective close. Collective: every rank returns rank 0's result.
PetscErrorCode CommitFile(MPI_Comm comm, const std::string &tmp, const std::string &path) {
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int err = rank == 0 ? CommitLocal(tmp, path) : 0;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "Cannot complete snapshot %s (from %s): %s", path.c_str(), tmp.c_str(), std::strerror(err));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteScalarAttr(MPI_Comm comm, const std::string &path, hid_t loc, const char *name, hid_t filetype,
                               hid_t memtype, const void *value) {
  PetscFunctionBegin;
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, space.get(), path, "creating dataspace for attribute '%s'", name);
  H5Id attr(H5Acreate2(loc, name, filetype, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, attr.get(), path, "creating attribute '%s'", name);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Awrite(attr.get(), memtype, value), path, "writing attribute '%s'", name);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, attr.Close(), path, "closing attribute '%s'", name);
  PetscFunctionReturn(0);
}

PetscErrorCode WriteStringAttr(MPI_Comm comm, const std::string &path, hid_t loc, const char *name,
                               const std::string &value) {
  PetscFunctionBegin;
  H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, type.get(), path, "copying string type for attribute '%s'", name);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Tset_size(type.get(), value.size() + 1), path,
               "sizing string attribute '%s'", name);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Tset_strpad(type.get(), H5T_STR_NULLTERM), path,
               "setting string padding of attribute '%s'", name);
  PetscCall(WriteScalarAttr(comm, path, loc, name, type.get(), type.get(), value.c_str()));
  PetscFunctionReturn(0);
}

// Creates dataset `name` under loc with nglobal rows of ncomp columns (1D when ncomp == 1).
PetscErrorCode CreateRows(MPI_Comm comm, const std::string &path, hid_t loc, const std::string &name, hid_t filetype,
                          PetscInt64 nglobal, int ncomp, H5Id *dset) {
  PetscFunctionBegin;
  const hsize_t fdims[2] = {(hsize_t)nglobal, (hsize_t)ncomp};
  H5Id fspace(H5Screate_simple(ncomp == 1 ? 1 : 2, fdims, nullptr), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, fspace.get(), path, "creating file dataspace for '%s'", name.c_str());

  H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, dcpl.get(), path, "creating dataset property list for '%s'", name.c_str());
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER), path,
               "setting fill time for '%s'", name.c_str());
  H5Id d(H5Dcreate2(loc, name.c_str(), filetype, fspace.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, d.get(), path, "creating dataset '%s'", name.c_str());
  *dset = std::move(d);
  PetscFunctionReturn(0);
}

// Writes this rank's contiguous rows [start, start+count) of dset (made by CreateRows, ncomp columns)
// collectively from buf (count * ncomp values; a valid pointer even when count is 0).
PetscErrorCode WriteRows(MPI_Comm comm, const std::string &path, hid_t dset, const std::string &name, hid_t memtype,
                         PetscInt64 nglobal, int ncomp, PetscInt64 start, PetscInt64 count, const void *buf,
                         hid_t dxpl) {
  PetscFunctionBegin;
  // An empty dataset has no storage to transfer to (nglobal is the same on all ranks, so all skip).
  if (nglobal == 0) PetscFunctionReturn(0);
  H5Id fspace(H5Dget_space(dset), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, fspace.get(), path, "getting file dataspace of '%s'", name.c_str());
  const int rank = ncomp == 1 ? 1 : 2;
  const hsize_t mdims[2] = {(hsize_t)std::max<PetscInt64>(count, 1), (hsize_t)ncomp};
  H5Id mspace(H5Screate_simple(rank, mdims, nullptr), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, mspace.get(), path, "creating memory dataspace for '%s'", name.c_str());
  if (count > 0) {
    const hsize_t off[2] = {(hsize_t)start, 0}, cnt[2] = {(hsize_t)count, (hsize_t)ncomp};
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr),
                 path, "selecting rows of '%s'", name.c_str());
  } else {
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Sselect_none(fspace.get()), path, "selecting no rows of '%s'", name.c_str());
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Sselect_none(mspace.get()), path, "selecting no rows of '%s'", name.c_str());
  }
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Dwrite(dset, memtype, mspace.get(), fspace.get(), dxpl, buf), path,
               "writing dataset '%s'", name.c_str());
  PetscFunctionReturn(0);
}

// ---------------------------------------------------------------------------------------------------
// Reading helpers
// ---------------------------------------------------------------------------------------------------

herr_t CollectLinkName(hid_t, const char *name, const H5L_info_t *, void *op_data) {
  static_cast<std::vector<std::string> *>(op_data)->emplace_back(name);
  return 0;
}

herr_t CollectAttrName(hid_t, const char *name, const H5A_info_t *, void *op_data) {
  static_cast<std::vector<std::string> *>(op_data)->emplace_back(name);
  return 0;
}

PetscErrorCode ReadStringAttr(MPI_Comm comm, const std::string &path, hid_t attr, const char *name,
                              std::string *value) {
  PetscFunctionBegin;
  H5Id type(H5Aget_type(attr), H5Tclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, type.get(), path, "getting type of attribute '%s'", name);
  PetscCheck(H5Tget_class(type.get()) == H5T_STRING, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: root attribute '%s' is not a string", path.c_str(), name);
  const htri_t isvar = H5Tis_variable_str(type.get());
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, isvar, path, "inspecting string attribute '%s'", name);
  if (isvar) {
    H5Id mtype(H5Tcopy(H5T_C_S1), H5Tclose);
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, mtype.get(), path, "copying string type");
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Tset_size(mtype.get(), H5T_VARIABLE), path, "sizing string type");
    char *s = nullptr;
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr, mtype.get(), &s), path, "reading attribute '%s'", name);
    *value = s ? s : "";
    if (s) H5free_memory(s);
  } else {
    const size_t sz = H5Tget_size(type.get());
    PetscCheck(sz > 0, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s: string attribute '%s' has no size",
               path.c_str(), name);
    std::vector<char> buf(sz + 1, '\0');
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr, type.get(), buf.data()), path, "reading attribute '%s'",
                 name);
    *value = std::string(buf.data(), strnlen(buf.data(), sz));
  }
  PetscFunctionReturn(0);
}

// Reads a one-element numeric root attribute as `memtype`. *found is false when it does not exist.
PetscErrorCode ReadNumberAttr(MPI_Comm comm, const std::string &path, hid_t loc, const char *name, hid_t memtype,
                              void *value, PetscBool *found) {
  PetscFunctionBegin;
  *found = PETSC_FALSE;
  const htri_t exists = H5Aexists(loc, name);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, exists, path, "checking for root attribute '%s'", name);
  if (!exists) PetscFunctionReturn(0);
  H5Id attr(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, attr.get(), path, "opening root attribute '%s'", name);
  H5Id type(H5Aget_type(attr.get()), H5Tclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, type.get(), path, "getting type of attribute '%s'", name);
  const H5T_class_t cls = H5Tget_class(type.get());
  PetscCheck(cls == H5T_INTEGER || cls == H5T_FLOAT, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: root attribute '%s' is not numeric", path.c_str(), name);
  H5Id space(H5Aget_space(attr.get()), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, space.get(), path, "getting dataspace of attribute '%s'", name);
  PetscCheck(H5Sget_simple_extent_npoints(space.get()) == 1, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: root attribute '%s' is not a single value", path.c_str(), name);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr.get(), memtype, value), path, "reading root attribute '%s'",
               name);
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode ReadRootAttributes(MPI_Comm comm, const std::string &path, hid_t file, SnapshotMeta *meta) {
  PetscFunctionBegin;
  PetscBool found;
  PetscInt64 iv = 0;
  PetscCall(ReadNumberAttr(comm, path, file, "time", H5T_NATIVE_DOUBLE, &meta->time, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s lacks the root attribute 'time'", path.c_str());
  PetscCall(ReadNumberAttr(comm, path, file, "step", H5T_NATIVE_INT64, &iv, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s lacks the root attribute 'step'", path.c_str());
  PetscCall(PetscIntCast(iv, &meta->step));
  PetscCall(ReadNumberAttr(comm, path, file, "dim", H5T_NATIVE_INT64, &iv, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s lacks the root attribute 'dim'", path.c_str());
  PetscCheck(iv >= 1 && iv <= 3, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s has invalid dim %" PetscInt64_FMT,
             path.c_str(), iv);
  meta->dim = (PetscInt)iv;
  PetscCall(ReadNumberAttr(comm, path, file, "gamma", H5T_NATIVE_DOUBLE, &meta->gamma, &found));

  std::vector<std::string> names;
  hsize_t idx = 0;
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED,
               H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, &idx, CollectAttrName, &names), path,
               "listing root attributes");
  for (const std::string &n : names) {
    if (n == "time" || n == "step" || n == "dim" || n == "gamma") continue;
    H5Id attr(H5Aopen(file, n.c_str(), H5P_DEFAULT), H5Aclose);
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, attr.get(), path, "opening root attribute '%s'", n.c_str());
    if (n == "setup" || n == "options") {
      PetscCall(ReadStringAttr(comm, path, attr.get(), n.c_str(), n == "setup" ? &meta->setup : &meta->options));
      continue;
    }
    // Any other single-valued numeric attribute is an extra: floats as real, integers as int64.
    H5Id type(H5Aget_type(attr.get()), H5Tclose);
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, type.get(), path, "getting type of attribute '%s'", n.c_str());
    H5Id space(H5Aget_space(attr.get()), H5Sclose);
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, space.get(), path, "getting dataspace of attribute '%s'",
                 n.c_str());
    if (H5Sget_simple_extent_npoints(space.get()) != 1) continue;
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls == H5T_FLOAT) {
      double d = 0;
      SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &d), path,
                   "reading root attribute '%s'", n.c_str());
      meta->extra_real[n] = d;
    } else if (cls == H5T_INTEGER) {
      PetscInt64 v = 0;
      SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr.get(), H5T_NATIVE_INT64, &v), path,
                   "reading root attribute '%s'", n.c_str());
      meta->extra_int[n] = v;
    }
  }
  PetscFunctionReturn(0);
}

// Checks that dset has nglobal rows (1D, or 2D with columns) and returns the number of columns.
PetscErrorCode DatasetColumns(MPI_Comm comm, const std::string &path, hid_t dset, const std::string &dname,
                              PetscInt64 nglobal, int *ncomp) {
  PetscFunctionBegin;
  H5Id space(H5Dget_space(dset), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, space.get(), path, "getting dataspace of '%s'", dname.c_str());
  const int nd = H5Sget_simple_extent_ndims(space.get());
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, nd, path, "getting rank of '%s'", dname.c_str());
  PetscCheck(nd == 1 || nd == 2, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: dataset %s has rank %d (expected 1 or 2)", path.c_str(), dname.c_str(), nd);
  hsize_t dims[2] = {0, 1};
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, H5Sget_simple_extent_dims(space.get(), dims, nullptr), path,
               "getting dimensions of '%s'", dname.c_str());
  if (nglobal >= 0) {
    PetscCheck((PetscInt64)dims[0] == nglobal, comm, PETSC_ERR_FILE_UNEXPECTED,
               "Snapshot file %s: dataset %s has %" PetscInt64_FMT " rows but /particles/id has %" PetscInt64_FMT,
               path.c_str(), dname.c_str(), (PetscInt64)dims[0], nglobal);
  }
  PetscCheck(dims[1] >= 1 && dims[1] <= 1024, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: dataset %s has %" PetscInt64_FMT " columns", path.c_str(), dname.c_str(),
             (PetscInt64)dims[1]);
  H5Id type(H5Dget_type(dset), H5Tclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, type.get(), path, "getting type of '%s'", dname.c_str());
  const H5T_class_t cls = H5Tget_class(type.get());
  PetscCheck(cls == H5T_INTEGER || cls == H5T_FLOAT, comm, PETSC_ERR_FILE_UNEXPECTED,
             "Snapshot file %s: dataset %s is not numeric", path.c_str(), dname.c_str());
  *ncomp = (int)dims[1];
  PetscFunctionReturn(0);
}

// Reads every numeric dataset of group `grp` into data->fields under prefix + name (skipping "id").
PetscErrorCode ReadGroupFields(MPI_Comm comm, const std::string &path, hid_t grp, const std::string &gname,
                               const std::string &prefix, SnapshotData *data, hid_t dxpl) {
  PetscFunctionBegin;
  std::vector<std::string> names;
  hsize_t idx = 0;
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED,
               H5Literate(grp, H5_INDEX_NAME, H5_ITER_INC, &idx, CollectLinkName, &names), path, "listing group /%s",
               gname.c_str());
  for (const std::string &n : names) {
    if (prefix.empty() && n == "id") continue;
    H5Id dset;
    PetscBool isdset;
    PetscCall(OpenIfType(comm, path, grp, n, H5I_DATASET, &dset, &isdset));
    if (!isdset) continue; // subgroups etc. are not particle fields
    const std::string dname = "/" + gname + "/" + n;
    int nc = 0;
    PetscCall(DatasetColumns(comm, path, dset.get(), dname, data->nglobal, &nc));
    std::vector<PetscReal> &vals = data->fields[prefix + n];
    vals.assign((size_t)data->nlocal * nc, 0);
    PetscCall(ReadRows(comm, path, dset.get(), dname, RealMemType(), nc, data->row_start, data->nlocal, vals.data(),
                       dxpl));
    data->ncomp[prefix + n] = nc;
  }
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode OpenIfType(MPI_Comm comm, const std::string &path, hid_t loc, const std::string &name, H5I_type_t want,
                          H5Id *obj, PetscBool *found) {
  PetscFunctionBegin;
  *found = PETSC_FALSE;
  const htri_t exists = H5Lexists(loc, name.c_str(), H5P_DEFAULT);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, exists, path, "checking for link '%s'", name.c_str());
  if (!exists) PetscFunctionReturn(0);
  H5Id o(H5Oopen(loc, name.c_str(), H5P_DEFAULT), H5Oclose);
  if (o.get() < 0) PetscFunctionReturn(0); // dangling link and the like: treat as absent
  if (H5Iget_type(o.get()) != want) PetscFunctionReturn(0);
  *obj = std::move(o);
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode ReadRows(MPI_Comm comm, const std::string &path, hid_t dset, const std::string &dname, hid_t memtype,
                        int ncomp, PetscInt64 start, PetscInt64 count, void *buf, hid_t dxpl) {
  PetscFunctionBegin;
  H5Id fspace(H5Dget_space(dset), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, fspace.get(), path, "getting dataspace of '%s'", dname.c_str());
  const hssize_t npoints = H5Sget_simple_extent_npoints(fspace.get());
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, npoints, path, "getting size of '%s'", dname.c_str());
  if (npoints == 0) PetscFunctionReturn(0); // empty dataset: nothing stored, nothing to read (same on all ranks)
  const int nd = H5Sget_simple_extent_ndims(fspace.get());
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, nd, path, "getting rank of '%s'", dname.c_str());
  const hsize_t mdims[2] = {(hsize_t)std::max<PetscInt64>(count, 1), (hsize_t)ncomp};
  H5Id mspace(H5Screate_simple(nd, mdims, nullptr), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, mspace.get(), path, "creating memory dataspace for '%s'", dname.c_str());
  if (count > 0) {
    const hsize_t off[2] = {(hsize_t)start, 0}, cnt[2] = {(hsize_t)count, (hsize_t)ncomp};
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED,
                 H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr), path,
                 "selecting rows of '%s'", dname.c_str());
  } else {
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Sselect_none(fspace.get()), path, "selecting no rows of '%s'", dname.c_str());
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Sselect_none(mspace.get()), path, "selecting no rows of '%s'", dname.c_str());
  }
  double dummy = 0;
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ,
               H5Dread(dset, memtype, mspace.get(), fspace.get(), dxpl, count > 0 ? buf : &dummy), path,
               "reading dataset %s", dname.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode OpenForReading(MPI_Comm comm, const std::string &path, const char *what, H5Id *out) {
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  // Rank 0 decides whether the file is there and is HDF5, so that all ranks fail alike.
  int status[2] = {0, 0}; // {0 ok | 1 missing | 2 not a regular file | 3 not HDF5, errno}
  if (rank == 0) {
    struct stat st;
    if (stat(path.c_str(), &st) != 0) status[0] = 1, status[1] = errno;
    else if (!S_ISREG(st.st_mode)) status[0] = 2;
    else {
#if H5_VERSION_GE(1, 12, 0)
      const htri_t is = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
      const htri_t is = H5Fis_hdf5(path.c_str());
#endif
      if (is <= 0) status[0] = 3;
    }
  }
  PetscCallMPI(MPI_Bcast(status, 2, MPI_INT, 0, comm));
  PetscCheck(status[0] != 1, comm, PETSC_ERR_FILE_OPEN, "%s %s cannot be opened: %s", what, path.c_str(),
             std::strerror(status[1]));
  PetscCheck(status[0] != 2, comm, PETSC_ERR_FILE_OPEN, "%s %s is not a regular file", what, path.c_str());
  PetscCheck(status[0] != 3, comm, PETSC_ERR_FILE_UNEXPECTED,
             "%s %s is not an HDF5 file (bad signature or corrupt)", what, path.c_str());

  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, fapl.get(), path, "creating file access property list");
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), path,
               "selecting the MPI-IO driver");
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  PetscCheck(file.get() >= 0, comm, PETSC_ERR_FILE_OPEN, "%s %s: HDF5 cannot open it (corrupt?)", what,
             path.c_str());
  *out = std::move(file);
  PetscFunctionReturn(0);
}

// -----------------------------------------------------------------------------------------------------
// WriteSnapshot
// -----------------------------------------------------------------------------------------------------

PetscErrorCode WriteSnapshot(MPI_Comm comm, const std::string &path, const SnapshotMeta &meta, PetscInt nlocal,
                             const PetscInt64 *ids, const std::vector<FieldView> &fields, std::string *uncommitted) {
  PetscMPIInt rank, size;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));

  // --- local argument checks, made collective so that every rank fails together -------------------
  int bad = 0;
  std::string why;
  if (nlocal < 0) bad = 1, why = "negative nlocal";
  if (!bad && nlocal > 0 && !ids) bad = 1, why = "ids is NULL";
  std::set<std::string> seen;
  std::string desc; // description of meta and field list; must agree across ranks
  for (const FieldView &f : fields) {
    if (bad) break;
    const std::string key = f.group + "/" + f.name;
    if (f.name.empty() || f.group.empty() || f.name.find('/') != std::string::npos) bad = 1, why = "bad field name";
    else if (f.ncomp < 1) bad = 1, why = "field " + key + " has ncomp < 1";
    else if (f.stride != 0 && f.stride < f.ncomp) bad = 1, why = "field " + key + " has 0 < stride < ncomp";
    else if (nlocal > 0 && !f.data) bad = 1, why = "field " + key + " has NULL data";
    else if (f.group == "particles" && f.name == "id") bad = 1, why = "field name 'id' is reserved";
    else if (!seen.insert(key).second) bad = 1, why = "duplicate field " + key;
    desc += key + ":" + std::to_string(f.ncomp) + ";";
  }
  {
    char num[128];
    std::snprintf(num, sizeof num, "%.17g|%" PetscInt_FMT "|%" PetscInt_FMT "|%.17g|", meta.time, meta.step, meta.dim,
                  meta.gamma);
    desc += num + meta.setup + "|" + meta.options + "|";
    for (const auto &kv : meta.extra_real) {
      std::snprintf(num, sizeof num, "%.17g", kv.second);
      desc += kv.first + "=" + num + ";";
    }
    for (const auto &kv : meta.extra_int) desc += kv.first + "=" + std::to_string(kv.second) + ";";
  }
  PetscInt64 nglobal = 0, nloc64 = nlocal;
  {
    int anybad = 0;
    PetscCallMPI(MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, comm));
    PetscCheck(!anybad, comm, PETSC_ERR_ARG_WRONG, "WriteSnapshot(%s): invalid arguments%s%s", path.c_str(),
               bad ? ": " : " on another rank", bad ? why.c_str() : "");
    const PetscInt64 h = (PetscInt64)(std::hash<std::string>{}(desc) >> 1);
    PetscInt64 hs[2] = {h, -h}, hr[2];
    PetscCallMPI(MPI_Allreduce(hs, hr, 2, MPIU_INT64, MPI_MIN, comm));
    PetscCheck(hr[0] == -hr[1], comm, PETSC_ERR_ARG_INCOMP,
               "WriteSnapshot(%s): meta data or field list differs between ranks", path.c_str());
    PetscCallMPI(MPI_Allreduce(&nloc64, &nglobal, 1, MPIU_INT64, MPI_SUM, comm));
  }
  for (PetscInt i = 0; i < nlocal && !bad; ++i)
    if (ids[i] < 0 || ids[i] >= nglobal) bad = 1;
  {
    int anybad = 0;
    PetscCallMPI(MPI_Allreduce(&bad, &anybad, 1, MPI_INT, MPI_MAX, comm));
    PetscCheck(!anybad, comm, PETSC_ERR_ARG_OUTOFRANGE,
               "WriteSnapshot(%s): particle ids must lie in [0, %" PetscInt64_FMT ")", path.c_str(), nglobal);
  }

  // --- redistribution plan: rows by id into even contiguous blocks ----------------------------------
  // Every rank sends its rows in id order, so that the rows bound for one block arrive in row order
  // and any range of block rows is one run of each send and each receive segment. The ids travel
  // once; the fields then travel in batches of block rows, one column at a time, so that the buffers
  // hold about one value per particle whatever the width of the fields.
  PetscInt64 bstart, bcount;
  BlockRange(nglobal, size, rank, &bstart, &bcount);

  std::vector<PetscMPIInt> scount(size, 0), sdispl(size, 0), rcount(size, 0), rdispl(size, 0);
  for (PetscInt i = 0; i < nlocal; ++i) scount[BlockOwner(ids[i], nglobal, size)]++;
  PetscCallMPI(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, comm));
  {
    // MPI counts are int: check (collectively) that the row counts fit.
    PetscInt64 stot = 0, rtot = 0;
    for (int r = 0; r < size; ++r) stot += scount[r], rtot += rcount[r];
    int big = stot > PETSC_MPI_INT_MAX || rtot > PETSC_MPI_INT_MAX ? 1 : 0, anybig = 0;
    PetscCallMPI(MPI_Allreduce(&big, &anybig, 1, MPI_INT, MPI_MAX, comm));
    PetscCheck(!anybig, comm, PETSC_ERR_SUP, "WriteSnapshot(%s): too many particles per rank for MPI int counts",
               path.c_str());
  }
  for (int r = 1; r < size; ++r) {
    sdispl[r] = sdispl[r - 1] + scount[r - 1];
    rdispl[r] = rdispl[r - 1] + rcount[r - 1];
  }
  const PetscMPIInt nrecv = size ? rdispl[size - 1] + rcount[size - 1] : 0;

  // order[j]: the local row in send slot j (ids ascending, hence grouped by the block that owns them).
  std::vector<PetscMPIInt> order(std::max<PetscInt>(nlocal, 1));
  std::iota(order.begin(), order.begin() + nlocal, 0);
  std::sort(order.begin(), order.begin() + nlocal, [ids](PetscMPIInt a, PetscMPIInt b) { return ids[a] < ids[b]; });
  // rrow[j]: the block row of received record j, from the ids, which are checked to be a permutation
  // (so the block's ids are bstart, bstart + 1, ... in order).
  std::vector<PetscMPIInt> rrow(std::max<PetscMPIInt>(nrecv, 1));
  {
    std::vector<PetscInt64> sids(std::max<PetscInt>(nlocal, 1)), rids(std::max<PetscMPIInt>(nrecv, 1));
    for (PetscInt j = 0; j < nlocal; ++j) sids[j] = ids[order[j]];
    PetscCallMPI(MPI_Alltoallv(sids.data(), scount.data(), sdispl.data(), MPIU_INT64, rids.data(), rcount.data(),
                               rdispl.data(), MPIU_INT64, comm));
    std::vector<char> filled((size_t)bcount, 0);
    int dup = nrecv == bcount ? 0 : 1;
    for (PetscMPIInt j = 0; j < nrecv && !dup; ++j) {
      const PetscInt64 row = rids[j] - bstart;
      if (row < 0 || row >= bcount || filled[row]) {
        dup = 1;
        break;
      }
      filled[row] = 1;
      rrow[j] = (PetscMPIInt)row; // row < bcount = nrecv, an int
    }
    int anydup = 0;
    PetscCallMPI(MPI_Allreduce(&dup, &anydup, 1, MPI_INT, MPI_MAX, comm));
    PetscCheck(!anydup, comm, PETSC_ERR_ARG_WRONG,
               "WriteSnapshot(%s): particle ids are not a permutation of 0..%" PetscInt64_FMT " (duplicates)",
               path.c_str(), nglobal - 1);
  }

  // --- collective HDF5 output ------------------------------------------------------------------------
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, fapl.get(), path, "creating file access property list");
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL), path,
               "selecting the MPI-IO driver");
#if H5_VERSION_GE(1, 10, 2)
  // 1.8 object headers: dense attribute storage, so long 'options' strings (>64 KiB) are allowed.
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), path,
               "setting file format bounds");
#else
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), path,
               "setting file format bounds");
#endif
#if H5_VERSION_GE(1, 10, 0)
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_coll_metadata_write(fapl.get(), 1), path,
               "enabling collective metadata writes");
#endif
  // Written under a temporary name that no snap_*.h5 pattern matches and renamed when complete, so
  // that a run killed during the write leaves no truncated snapshot (only PATH.tmp).
  const std::string tmp = path + ".tmp";
  H5Id file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_OPEN, file.get(), tmp, "cannot create the file");
  {
    H5Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, dxpl.get(), path, "creating transfer property list");
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), path,
                 "selecting collective transfers");

    // Root attributes.
    const int step = (int)meta.step, dim = (int)meta.dim;
    PetscCall(WriteScalarAttr(comm, path, file.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &meta.time));
    PetscCall(WriteScalarAttr(comm, path, file.get(), "step", H5T_NATIVE_INT, H5T_NATIVE_INT, &step));
    PetscCall(WriteScalarAttr(comm, path, file.get(), "dim", H5T_NATIVE_INT, H5T_NATIVE_INT, &dim));
    PetscCall(WriteScalarAttr(comm, path, file.get(), "gamma", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &meta.gamma));
    PetscCall(WriteStringAttr(comm, path, file.get(), "setup", meta.setup));
    PetscCall(WriteStringAttr(comm, path, file.get(), "options", meta.options));
    for (const auto &kv : meta.extra_real)
      PetscCall(WriteScalarAttr(comm, path, file.get(), kv.first.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                &kv.second));
    for (const auto &kv : meta.extra_int)
      PetscCall(WriteScalarAttr(comm, path, file.get(), kv.first.c_str(), H5T_STD_I64LE, H5T_NATIVE_INT64,
                                &kv.second));

    // Groups: /particles always, plus every other group named by a field (intermediate groups too).
    H5Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, lcpl.get(), path, "creating link property list");
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_create_intermediate_group(lcpl.get(), 1), path,
                 "enabling intermediate groups");
    std::map<std::string, H5Id> groups;
    auto open_group = [&](const std::string &g) -> hid_t {
      auto it = groups.find(g);
      if (it != groups.end()) return it->second.get();
      H5Id gid(H5Gcreate2(file.get(), g.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      const hid_t h = gid.get();
      if (h >= 0) groups.emplace(g, std::move(gid));
      return h;
    };
    hid_t pg = open_group("particles");
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, pg, path, "creating group /particles");
    {
      std::vector<PetscInt64> bids(std::max<PetscInt64>(bcount, 1));
      std::iota(bids.begin(), bids.end(), bstart);
      H5Id dset;
      PetscCall(CreateRows(comm, path, pg, "id", H5T_STD_I64LE, nglobal, 1, &dset));
      PetscCall(WriteRows(comm, path, dset.get(), "id", H5T_NATIVE_INT64, nglobal, 1, bstart, bcount, bids.data(),
                          dxpl.get()));
      SPMHD_H5CALL(comm, PETSC_ERR_LIB, dset.Close(), path, "closing dataset 'id'");
    }

    // A field of ncomp columns goes in batches of `rows(ncomp)` block rows, about one column's worth
    // of values; every rank takes part in every batch (bmax: the longest block).
    const PetscInt64 bmax = (nglobal + size - 1) / size;
    auto rows = [bmax](int ncomp) { return std::max<PetscInt64>((bmax + ncomp - 1) / ncomp, 1); };
    size_t batch_len = 1; // values in the largest batch, so that its buffer is allocated once
    for (const FieldView &f : fields) batch_len = std::max(batch_len, (size_t)(rows(f.ncomp) * f.ncomp));
    std::vector<PetscReal> svals(std::max<PetscInt>(nlocal, 1)), rvals(std::max<PetscMPIInt>(nrecv, 1)),
        batch(batch_len);
    std::vector<PetscInt64> rstart(size); // first id of each block
    for (int r = 0; r < size; ++r) {
      PetscInt64 n;
      BlockRange(nglobal, size, r, &rstart[r], &n);
    }
    // [slo[r], shi[r]): the batch's run of the send segment to rank r; rlo, rhi: of the receive
    // segment from rank r; scnt, rcnt: their lengths.
    std::vector<PetscMPIInt> slo(size), shi(size), scnt(size), rlo(size), rhi(size), rcnt(size);
    for (const FieldView &f : fields) {
      const hid_t g = open_group(f.group);
      SPMHD_H5CALL(comm, PETSC_ERR_LIB, g, path, "creating group /%s", f.group.c_str());
      H5Id dset;
      PetscCall(CreateRows(comm, path, g, f.name, H5T_IEEE_F64LE, nglobal, f.ncomp, &dset));
      const int nc = f.ncomp;
      const size_t stride = f.stride ? f.stride : nc;
      const PetscInt64 k = rows(nc);
      shi = sdispl;
      rhi = rdispl;
      for (PetscInt64 lo = 0; lo < bmax; lo += k) {
        for (int r = 0; r < size; ++r) {
          slo[r] = shi[r];
          while (shi[r] < sdispl[r] + scount[r] && ids[order[shi[r]]] - rstart[r] < lo + k) ++shi[r];
          scnt[r] = shi[r] - slo[r];
          rlo[r] = rhi[r];
          while (rhi[r] < rdispl[r] + rcount[r] && rrow[rhi[r]] < lo + k) ++rhi[r];
          rcnt[r] = rhi[r] - rlo[r];
        }
        for (int c = 0; c < nc; ++c) {
          for (int r = 0; r < size; ++r)
            for (PetscMPIInt j = slo[r]; j < shi[r]; ++j) svals[j] = f.data[order[j] * stride + c];
          PetscCallMPI(MPI_Alltoallv(svals.data(), scnt.data(), slo.data(), MPIU_REAL, rvals.data(), rcnt.data(),
                                     rlo.data(), MPIU_REAL, comm));
          for (int r = 0; r < size; ++r)
            for (PetscMPIInt j = rlo[r]; j < rhi[r]; ++j) batch[(size_t)(rrow[j] - lo) * nc + c] = rvals[j];
        }
        const PetscInt64 count = std::max<PetscInt64>(std::min(bcount - lo, k), 0);
        PetscCall(WriteRows(comm, path, dset.get(), f.name, RealMemType(), nglobal, nc, bstart + lo, count,
                            batch.data(), dxpl.get()));
      }
      SPMHD_H5CALL(comm, PETSC_ERR_LIB, dset.Close(), path, "closing dataset '%s'", f.name.c_str());
    }
    for (auto &kv : groups)
      SPMHD_H5CALL(comm, PETSC_ERR_LIB, kv.second.Close(), path, "closing group /%s", kv.first.c_str());
  }
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_WRITE, file.Close(), path, "closing (flushing) the file");
  if (uncommitted) *uncommitted = tmp;
  else PetscCall(CommitFile(comm, tmp, path));
  PetscFunctionReturn(0);
}

// -----------------------------------------------------------------------------------------------------
// WriteXdmf
// -----------------------------------------------------------------------------------------------------

std::string XdmfText(const std::string &h5_name, PetscInt64 nglobal, double time, const std::vector<FieldView> &fields) {
  const std::string h5 = XmlEscape(h5_name);
  const std::string n = std::to_string(nglobal);
  auto item = [&](const std::string &dset, int ncomp, const char *numtype, int prec) {
    return "        <DataItem Dimensions=\"" + n + (ncomp > 1 ? " " + std::to_string(ncomp) : std::string()) +
           "\" NumberType=\"" + numtype + "\" Precision=\"" + std::to_string(prec) + "\" Format=\"HDF\">" + h5 +
           ":" + XmlEscape(dset) + "</DataItem>\n";
  };
  char tbuf[64];
  std::snprintf(tbuf, sizeof tbuf, "%.17g", time);
  std::string s;
  s += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n  <Domain>\n";
  s += "    <Grid Name=\"particles\" GridType=\"Uniform\">\n";
  s += std::string("      <Time Value=\"") + tbuf + "\"/>\n";
  s += "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n + "\" NodesPerElement=\"1\"/>\n";
  s += "      <Geometry GeometryType=\"XYZ\">\n" + item("/particles/x", 3, "Float", 8) + "      </Geometry>\n";
  s += "      <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n" +
       item("/particles/id", 1, "Int", 8) + "      </Attribute>\n";
  for (const FieldView &f : fields) {
    if (f.group == "particles" && f.name == "x") continue; // the geometry
    const char *type = f.ncomp == 1   ? "Scalar"
                       : f.ncomp == 3 ? "Vector"
                       : f.ncomp == 6 ? "Tensor6"
                       : f.ncomp == 9 ? "Tensor"
                                      : "Matrix";
    const std::string label = f.group == "particles" ? f.name : f.group + "/" + f.name;
    s += "      <Attribute Name=\"" + XmlEscape(label) + "\" AttributeType=\"" + type + "\" Center=\"Node\">\n" +
         item("/" + f.group + "/" + f.name, f.ncomp, "Float", 8) + "      </Attribute>\n";
  }
  s += "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return s;
}

PetscErrorCode WriteXdmf(MPI_Comm comm, const std::string &xmf_path, const std::string &h5_name, PetscInt64 nglobal,
                         double time, const std::vector<FieldView> &fields) {
  PetscMPIInt rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  bool have_x = false;
  for (const FieldView &f : fields)
    if (f.group == "particles" && f.name == "x" && f.ncomp == 3) have_x = true;
  PetscCheck(have_x, comm, PETSC_ERR_ARG_WRONG, "WriteXdmf(%s): fields must include particles/x with 3 components",
             xmf_path.c_str());
  PetscCheck(nglobal >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "WriteXdmf(%s): negative particle count",
             xmf_path.c_str());

  int err = 0; // errno of a failure on rank 0
  if (rank == 0) {
    err = WriteReplacing(xmf_path, XdmfText(h5_name, nglobal, time, fields));
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "Cannot write XDMF file %s: %s", xmf_path.c_str(), std::strerror(err));
  PetscFunctionReturn(0);
}

// -----------------------------------------------------------------------------------------------------
// XdmfSeriesLocal
// -----------------------------------------------------------------------------------------------------

int XdmfSeriesLocal(const std::string &dir) {
  int err = 0;
  // Snapshot indices present: snap_<digits>.h5 with its snap_<digits>.xmf beside it.
  std::vector<std::pair<long long, std::string>> snaps;
  if (DIR *d = opendir(dir.c_str())) {
    while (const dirent *e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() <= 8 || n.compare(0, 5, "snap_") != 0 || n.compare(n.size() - 3, 3, ".h5") != 0) continue;
      const std::string digits = n.substr(5, n.size() - 8);
      if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
      snaps.emplace_back(std::stoll(digits), n.substr(0, n.size() - 3));
    }
    closedir(d);
  } else err = errno ? errno : EIO;
  std::sort(snaps.begin(), snaps.end());
  std::string s;
  s += "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n  <Domain>\n";
  s += "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto &sn : snaps) {
    // The grid of the snapshot's own XDMF (WriteXdmf), renamed after the snapshot and indented.
    FILE *fp = std::fopen((dir + "/" + sn.second + ".xmf").c_str(), "r");
    if (!fp) continue;
    std::string x;
    char buf[4096];
    for (size_t k; (k = std::fread(buf, 1, sizeof buf, fp)) > 0;) x.append(buf, k);
    std::fclose(fp);
    const size_t b = x.find("<Grid "), e = x.rfind("</Grid>");
    if (b == std::string::npos || e == std::string::npos || e < b) continue;
    std::string g = x.substr(b, e + 7 - b);
    const std::string from = "Name=\"particles\"";
    const size_t nm = g.find(from);
    if (nm != std::string::npos && nm < g.find('>')) g.replace(nm, from.size(), "Name=\"" + XmlEscape(sn.second) + "\"");
    std::string ind = "      ";
    for (char c : g) {
      ind += c;
      if (c == '\n') ind += "  ";
    }
    s += ind + "\n";
  }
  s += "    </Grid>\n  </Domain>\n</Xdmf>\n";
  if (!err) err = WriteReplacing(dir + "/snapshots.xmf", s);
  return err;
}

// -----------------------------------------------------------------------------------------------------
// ReadSnapshot
// -----------------------------------------------------------------------------------------------------

PetscErrorCode ReadSnapshot(MPI_Comm comm, const std::string &path, SnapshotData *out) {
  PetscMPIInt rank, size;

  PetscFunctionBegin;
  PetscCheck(out, comm, PETSC_ERR_ARG_NULL, "ReadSnapshot(%s): output pointer is NULL", path.c_str());
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  H5ErrorSilencer silence;

  H5Id file;
  PetscCall(OpenForReading(comm, path, "Snapshot file", &file));

  SnapshotData data;
  PetscCall(ReadRootAttributes(comm, path, file.get(), &data.meta));
  {
    H5Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, dxpl.get(), path, "creating transfer property list");
    SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), path,
                 "selecting collective transfers");

    H5Id pgrp, idset;
    PetscBool found;
    PetscCall(OpenIfType(comm, path, file.get(), "particles", H5I_GROUP, &pgrp, &found));
    PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s lacks the group /particles", path.c_str());
    PetscCall(OpenIfType(comm, path, pgrp.get(), "id", H5I_DATASET, &idset, &found));
    PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s lacks the dataset /particles/id",
               path.c_str());
    int nc = 0;
    {
      H5Id space(H5Dget_space(idset.get()), H5Sclose);
      SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, space.get(), path, "getting dataspace of /particles/id");
      const int nd = H5Sget_simple_extent_ndims(space.get());
      PetscCheck(nd == 1, comm, PETSC_ERR_FILE_UNEXPECTED, "Snapshot file %s: /particles/id is not one-dimensional",
                 path.c_str());
      hsize_t n = 0;
      SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, H5Sget_simple_extent_dims(space.get(), &n, nullptr), path,
                   "getting size of /particles/id");
      data.nglobal = (PetscInt64)n;
    }
    PetscCall(DatasetColumns(comm, path, idset.get(), "/particles/id", data.nglobal, &nc));
    PetscInt64 count;
    BlockRange(data.nglobal, size, rank, &data.row_start, &count);
    PetscCall(PetscIntCast(count, &data.nlocal));
    data.ids.assign((size_t)data.nlocal, 0);
    PetscCall(ReadRows(comm, path, idset.get(), "/particles/id", H5T_NATIVE_INT64, 1, data.row_start, data.nlocal,
                       data.ids.data(), dxpl.get()));
    PetscCall(ReadGroupFields(comm, path, pgrp.get(), "particles", "", &data, dxpl.get()));

    H5Id rgrp;
    PetscCall(OpenIfType(comm, path, file.get(), "restart", H5I_GROUP, &rgrp, &found));
    if (found) PetscCall(ReadGroupFields(comm, path, rgrp.get(), "restart", "restart/", &data, dxpl.get()));
  }
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, file.Close(), path, "closing the file");
  *out = std::move(data);
  PetscFunctionReturn(0);
}

} // namespace spmhd::io
