// Parallel HDF5 particle snapshots: collective writer (rows redistributed into global id order),
// collective block reader, and an XDMF companion file so ParaView/VisIt can open the particles.
#pragma once
#include <petscsys.h>

#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace spmhd::io {

struct SnapshotMeta {
  double time = 0;
  PetscInt step = 0;
  PetscInt dim = 3;
  double gamma = 5.0 / 3.0;
  std::string setup, options;
  std::map<std::string, double> extra_real; // extra root attributes
  std::map<std::string, PetscInt64> extra_int;
};

struct FieldView { // ncomp values per particle, particle-major (x0 y0 z0 x1 y1 z1 ...)
  std::string name;
  int ncomp;
  const PetscReal *data; // particle i's values at data[i * stride + c], c < ncomp
  std::string group = "particles";
  int stride = 0; // values from one particle to the next; 0: ncomp (packed rows)
};

// ids[i]: global id of local row i; the ids over all ranks are exactly 0..N-1 (N = sum of nlocal).
// Rows are written in id order. Collective; meta and the field list (names, groups, ncomp) must be
// identical on all ranks.
// The file is written as PATH.tmp and, once complete, committed (CommitLocal); with uncommitted
// given, it is left under that name, returned there, for the caller to commit.
PetscErrorCode WriteSnapshot(MPI_Comm comm, const std::string &path, const SnapshotMeta &meta, PetscInt nlocal,
                             const PetscInt64 *ids, const std::vector<FieldView> &fields, std::string *uncommitted = nullptr);

// Rank 0 (no MPI): tmp to disk (fsync), renamed to path (atomic within a directory), and the
// directory entry to disk. 0, or the errno of the failure (tmp is removed then).
int CommitLocal(const std::string &tmp, const std::string &path);

// Rank 0 (no MPI): writes s to path through path.tmp and a rename; 0 or the errno of the failure.
int WriteReplacing(const std::string &path, const std::string &s);

// Rank 0's completion of a snapshot's files in a thread of its own, so that the time loop goes on
// while the disk takes them (the fsync of a 6 MB snapshot: about 23 ms on the 2-core machine).
// A job is plain file work (no MPI, PETSc or HDF5); it returns 0 or an errno and says what failed.
// One job at a time: Wait (collective) joins it and stops the run with its error; the next Start
// or Run waits first, and the destructor joins a job left (its error then goes to stderr).
class BackgroundCommit {
 public:
  using Job = std::function<int(std::string *what)>;
  BackgroundCommit() = default;
  BackgroundCommit(const BackgroundCommit &) = delete;
  BackgroundCommit &operator=(const BackgroundCommit &) = delete;
  ~BackgroundCommit();
  PetscErrorCode Start(MPI_Comm comm, Job job);  // rank 0's job in the background
  PetscErrorCode Run(MPI_Comm comm, Job job);    // rank 0's job now (collective)
  PetscErrorCode Wait(MPI_Comm comm);

 private:
  std::thread worker_;
  int err_ = 0;
  std::string what_;
};

// The XDMF text of a snapshot whose fields include particles/x with 3 components (WriteXdmf).
std::string XdmfText(const std::string &h5_name, PetscInt64 nglobal, double time, const std::vector<FieldView> &fields);

// Rank 0 writes the XDMF; h5_name is the file name of the HDF5 snapshot relative to the xmf's directory.
// Collective (every rank returns rank 0's success or failure).
PetscErrorCode WriteXdmf(MPI_Comm comm, const std::string &xmf_path, const std::string &h5_name, PetscInt64 nglobal,
                         double time, const std::vector<FieldView> &fields);

// (Re)writes DIR/snapshots.xmf: one XDMF temporal collection (GridType Collection,
// CollectionType Temporal) holding the grid of every DIR/snap_NNNNN.xmf whose snap_NNNNN.h5 is
// present, in index order, each with its own time. Built from the directory, so it stays right
// after a restart or when snapshots are removed. Rank 0's work (no MPI, run by
// BackgroundCommit's jobs): 0 or the errno of the failure.
int XdmfSeriesLocal(const std::string &dir);

struct SnapshotData {
  SnapshotMeta meta;
  PetscInt64 nglobal = 0;
  PetscInt64 row_start = 0;
  PetscInt nlocal = 0;
  std::vector<PetscInt64> ids;                          // this rank's contiguous block of rows
  std::map<std::string, std::vector<PetscReal>> fields; // key "x", "v", ... and "restart/NAME" for other groups
  std::map<std::string, int> ncomp;
};

// Collective. Each rank reads an even contiguous block of rows of every dataset in /particles (and
// /restart if present). A missing, unreadable or corrupt file is an error (PETSC_ERR_FILE_OPEN or
// PETSC_ERR_FILE_UNEXPECTED) whose message names the file and what is wrong.
PetscErrorCode ReadSnapshot(MPI_Comm comm, const std::string &path, SnapshotData *out);

} // namespace spmhd::io
