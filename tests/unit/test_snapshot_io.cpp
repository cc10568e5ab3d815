// Standalone MPI test for spmhd::io snapshots: parallel HDF5 write/read round trip with shuffled ids,
// id ordering on disk, root attributes, XDMF companion, and error returns for bad files.
// Build: mpicxx -std=c++17 -O2 -Wall -Wextra -I<root>/src $(pkg-config --cflags petsc hdf5-openmpi)
//        src/io/snapshot.cpp tests/unit/test_snapshot_io.cpp -o test_snapshot_io
//        $(pkg-config --libs petsc hdf5-openmpi)
// Run:   mpiexec -n {1,2,4} ./test_snapshot_io
#include "io/snapshot.hpp"

#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

using namespace spmhd::io;

namespace {

MPI_Comm g_comm = MPI_COMM_WORLD;
int g_rank = 0, g_size = 1;
int g_pass = 0, g_fail = 0;

// Collective check: passes only if it passes on every rank (ranks that have nothing to check pass true).
void Check(bool ok, const std::string &what) {
  int mine = ok ? 1 : 0, all = 0;
  MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, g_comm);
  if (!mine) std::printf("[rank %d] FAILED: %s\n", g_rank, what.c_str());
  if (all) ++g_pass;
  else {
    ++g_fail;
    if (g_rank == 0 && mine) std::printf("FAILED (on another rank): %s\n", what.c_str());
  }
  std::fflush(stdout);
}

// Known field values as functions of the global id (evaluated identically when checking).
double Xval(PetscInt64 id, int c) { return 0.5 * (double)id + 0.25 * c + 1.0 / (double)(id + 3); }
double Vval(PetscInt64 id, int c) { return -1e-3 * (double)(id * (c + 1)) + std::sin((double)id + c); }
double Mval(PetscInt64 id) { return 1.0 / (1.0 + (double)id); }
double Hval(PetscInt64 id) { return std::sqrt((double)id + 2.0); }

int NLocalOf(int rank) { return 37 + 11 * rank; }

// Fixed pseudo-random permutation of 0..n-1 (Fisher-Yates with a 64-bit LCG, fixed seed).
std::vector<PetscInt64> Permutation(PetscInt64 n) {
  std::vector<PetscInt64> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  for (PetscInt64 i = n - 1; i > 0; --i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const PetscInt64 j = (PetscInt64)((s >> 33) % (std::uint64_t)(i + 1));
    std::swap(p[i], p[j]);
  }
  return p;
}

// Calls ReadSnapshot with PETSc's return error handler; returns the error code (0 on success).
PetscErrorCode TryRead(const std::string &path, SnapshotData *out, std::string *msg) {
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
  const PetscErrorCode ierr = ReadSnapshot(g_comm, path, out);
  PetscCall(PetscPopErrorHandler());
  msg->clear();
  if (ierr) {
    const char *text = nullptr;
    char *specific = nullptr;
    if (!PetscErrorMessage(ierr, &text, &specific) && specific) *msg = specific;
  }
  return ierr;
}

bool FileContains(const std::string &text, const std::string &needle) {
  return text.find(needle) != std::string::npos;
}

} // namespace

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  PetscCallMPI(MPI_Comm_rank(g_comm, &g_rank));
  PetscCallMPI(MPI_Comm_size(g_comm, &g_size));

  // --- temporary directory named after rank 0's pid ---------------------------------------------------
  int pid = (int)getpid();
  PetscCallMPI(MPI_Bcast(&pid, 1, MPI_INT, 0, g_comm));
  const std::string dir = "/tmp/spmhd_test_snapshot_io_" + std::to_string(pid);
  int mk = 0;
  if (g_rank == 0) mk = mkdir(dir.c_str(), 0700);
  PetscCallMPI(MPI_Bcast(&mk, 1, MPI_INT, 0, g_comm));
  PetscCheck(mk == 0, g_comm, PETSC_ERR_FILE_OPEN, "cannot create %s", dir.c_str());
  const std::string h5name = "snap_00042.h5";
  const std::string h5path = dir + "/" + h5name, xmfpath = dir + "/snap_00042.xmf";

  // --- particles: uneven counts, ids shuffled across ranks ---------------------------------------------
  PetscInt64 nglobal = 0, offset = 0;
  for (int r = 0; r < g_size; ++r) {
    if (r < g_rank) offset += NLocalOf(r);
    nglobal += NLocalOf(r);
  }
  const PetscInt nlocal = NLocalOf(g_rank);
  const std::vector<PetscInt64> perm = Permutation(nglobal);
  std::vector<PetscInt64> ids(perm.begin() + offset, perm.begin() + offset + nlocal);
  std::vector<PetscReal> x(3 * nlocal), v(3 * nlocal), m(nlocal), h(nlocal);
  for (PetscInt i = 0; i < nlocal; ++i) {
    for (int c = 0; c < 3; ++c) {
      x[3 * i + c] = Xval(ids[i], c);
      v[3 * i + c] = Vval(ids[i], c);
    }
    m[i] = Mval(ids[i]);
    h[i] = Hval(ids[i]);
  }
  const std::vector<FieldView> fields = {
      {"x", 3, x.data()}, {"v", 3, v.data()}, {"m", 1, m.data()}, {"h_guess", 1, h.data(), "restart"}};

  SnapshotMeta meta;
  meta.time = 1.25;
  meta.step = 42;
  meta.dim = 3;
  meta.gamma = 1.4;
  meta.setup = "orszag_tang";
  {
    std::ostringstream os; // a long options string (> 64 KiB, beyond compact attribute storage)
    for (int i = 0; os.tellp() < 70000; ++i) os << "-opt_" << i << " " << i * 0.5 << " ";
    meta.options = os.str();
  }
  meta.extra_real["t_dump"] = 0.125;
  meta.extra_int["nsinks"] = (PetscInt64)1 << 40;

  // --- write + XDMF -----------------------------------------------------------------------------------
  PetscCall(WriteSnapshot(g_comm, h5path, meta, nlocal, ids.data(), fields));
  PetscCall(WriteXdmf(g_comm, xmfpath, h5name, nglobal, meta.time, fields));

  // --- read back on the same communicator ---------------------------------------------------------------
  {
    SnapshotData d;
    std::string msg;
    const PetscErrorCode ierr = TryRead(h5path, &d, &msg);
    Check(ierr == 0, "ReadSnapshot of the written file succeeds " + msg);
    Check(d.nglobal == nglobal, "nglobal matches");
    const PetscInt64 q = nglobal / g_size, r = nglobal % g_size;
    const PetscInt64 start = g_rank * q + std::min<PetscInt64>(g_rank, r), cnt = q + (g_rank < r ? 1 : 0);
    Check(d.row_start == start && d.nlocal == cnt, "even contiguous block of rows");
    bool idok = (PetscInt64)d.ids.size() == cnt;
    for (size_t i = 0; idok && i < d.ids.size(); ++i) idok = d.ids[i] == start + (PetscInt64)i;
    Check(idok, "ids of the block are row_start..row_start+nlocal-1");
    Check(d.fields.size() == 4 && d.fields.count("x") && d.fields.count("v") && d.fields.count("m") &&
              d.fields.count("restart/h_guess"),
          "field set is {x, v, m, restart/h_guess}");
    Check(d.ncomp["x"] == 3 && d.ncomp["v"] == 3 && d.ncomp["m"] == 1 && d.ncomp["restart/h_guess"] == 1,
          "ncomp of fields");
    bool xok = d.fields["x"].size() == (size_t)(3 * cnt), vok = d.fields["v"].size() == (size_t)(3 * cnt);
    bool mok = d.fields["m"].size() == (size_t)cnt, hok = d.fields["restart/h_guess"].size() == (size_t)cnt;
    for (PetscInt i = 0; idok && xok && vok && mok && hok && i < d.nlocal; ++i) {
      const PetscInt64 id = d.ids[i];
      for (int c = 0; c < 3; ++c) {
        xok = xok && d.fields["x"][3 * i + c] == Xval(id, c);
        vok = vok && d.fields["v"][3 * i + c] == Vval(id, c);
      }
      mok = mok && d.fields["m"][i] == Mval(id);
      hok = hok && d.fields["restart/h_guess"][i] == Hval(id);
    }
    Check(xok, "x values equal f(id) exactly");
    Check(vok, "v values equal f(id) exactly");
    Check(mok, "m values equal f(id) exactly");
    Check(hok, "restart/h_guess values equal f(id) exactly");
    Check(d.meta.time == meta.time && d.meta.step == meta.step && d.meta.dim == meta.dim &&
              d.meta.gamma == meta.gamma,
          "time, step, dim, gamma attributes");
    Check(d.meta.setup == meta.setup, "setup attribute");
    Check(d.meta.options == meta.options, "long options attribute (" + std::to_string(meta.options.size()) + " B)");
    Check(d.meta.extra_real.size() == 1 && d.meta.extra_real.count("t_dump") &&
              d.meta.extra_real.at("t_dump") == 0.125,
          "extra_real attribute");
    Check(d.meta.extra_int.size() == 1 && d.meta.extra_int.count("nsinks") &&
              d.meta.extra_int.at("nsinks") == ((PetscInt64)1 << 40),
          "extra_int attribute");
  }

  // --- serial HDF5 look at the file on rank 0 -----------------------------------------------------------
  {
    bool ordered = true, types = true;
    if (g_rank == 0) {
      ordered = false;
      types = false;
      const hid_t f = H5Fopen(h5path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (f >= 0) {
        const hid_t ds = H5Dopen2(f, "/particles/id", H5P_DEFAULT);
        if (ds >= 0) {
          const hid_t sp = H5Dget_space(ds);
          hsize_t n = 0;
          if (H5Sget_simple_extent_ndims(sp) == 1 && H5Sget_simple_extent_dims(sp, &n, nullptr) == 1 &&
              (PetscInt64)n == nglobal) {
            std::vector<long long> buf(n);
            if (H5Dread(ds, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0) {
              ordered = true;
              for (hsize_t i = 0; i < n; ++i) ordered = ordered && buf[i] == (long long)i;
            }
          }
          H5Sclose(sp);
          H5Dclose(ds);
        }
        // layout: x is N x 3, m is 1D N, restart/h_guess exists, step attribute is a native int
        const hid_t dx = H5Dopen2(f, "/particles/x", H5P_DEFAULT), dm = H5Dopen2(f, "/particles/m", H5P_DEFAULT),
                    dh = H5Dopen2(f, "/restart/h_guess", H5P_DEFAULT), as = H5Aopen(f, "step", H5P_DEFAULT);
        if (dx >= 0 && dm >= 0 && dh >= 0 && as >= 0) {
          const hid_t sx = H5Dget_space(dx), sm = H5Dget_space(dm), ta = H5Aget_type(as);
          hsize_t d2[2] = {0, 0}, d1 = 0;
          types = H5Sget_simple_extent_ndims(sx) == 2 && H5Sget_simple_extent_dims(sx, d2, nullptr) == 2 &&
                  (PetscInt64)d2[0] == nglobal && d2[1] == 3 && H5Sget_simple_extent_ndims(sm) == 1 &&
                  H5Sget_simple_extent_dims(sm, &d1, nullptr) == 1 && (PetscInt64)d1 == nglobal &&
                  H5Tequal(ta, H5T_NATIVE_INT) > 0;
          H5Sclose(sx);
          H5Sclose(sm);
          H5Tclose(ta);
        }
        if (as >= 0) H5Aclose(as);
        if (dh >= 0) H5Dclose(dh);
        if (dm >= 0) H5Dclose(dm);
        if (dx >= 0) H5Dclose(dx);
        H5Fclose(f);
      }
    }
    Check(ordered, "serial read on rank 0: /particles/id is 0..N-1 in order");
    Check(types, "serial read on rank 0: x is Nx3, m is N, /restart/h_guess exists, step is H5T_NATIVE_INT");
  }

  // --- XDMF ------------------------------------------------------------------------------------------------
  {
    bool ok = true;
    std::string missing;
    if (g_rank == 0) {
      std::ifstream in(xmfpath);
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string text = ss.str();
      ok = in.good() || !text.empty();
      for (const char *needle : {"x", "v", "m", "h_guess", "Polyvertex", "XYZ", "Time Value=\"1.25\""}) {
        if (!FileContains(text, needle)) ok = false, missing += std::string(" ") + needle;
      }
      for (const std::string &needle : {h5name + ":/particles/x", h5name + ":/particles/v", h5name + ":/particles/m",
                                        h5name + ":/restart/h_guess", "\"" + std::to_string(nglobal) + "\"",
                                        "\"" + std::to_string(nglobal) + " 3\""}) {
        if (!FileContains(text, needle)) ok = false, missing += " " + needle;
      }
    }
    Check(ok, "XDMF exists and mentions every field and N" + (missing.empty() ? "" : " (missing:" + missing + ")"));
  }

  // --- error cases --------------------------------------------------------------------------------------
  {
    SnapshotData d;
    std::string msg;
    const std::string missing = dir + "/does_not_exist.h5";
    PetscErrorCode ierr = TryRead(missing, &d, &msg);
    Check(ierr == PETSC_ERR_FILE_OPEN, "missing file gives PETSC_ERR_FILE_OPEN (got " + std::to_string(ierr) + ")");
    Check(FileContains(msg, missing), "missing-file message names the file: " + msg);

    const std::string garbage = dir + "/garbage.h5";
    if (g_rank == 0) {
      std::ofstream g(garbage, std::ios::binary);
      std::uint32_t s = 12345;
      for (int i = 0; i < 8192; ++i) {
        s = s * 1664525u + 1013904223u;
        g.put((char)(s >> 24));
      }
    }
    PetscCallMPI(MPI_Barrier(g_comm));
    ierr = TryRead(garbage, &d, &msg);
    Check(ierr == PETSC_ERR_FILE_UNEXPECTED || ierr == PETSC_ERR_FILE_OPEN,
          "garbage file gives a file error (got " + std::to_string(ierr) + ")");
    Check(FileContains(msg, garbage), "garbage-file message names the file: " + msg);

    // Valid HDF5 with the root attributes and /particles, but no /particles/id.
    const std::string noid = dir + "/no_id.h5";
    if (g_rank == 0) {
      const hid_t f = H5Fcreate(noid.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      const hid_t sp = H5Screate(H5S_SCALAR);
      const double t = 0.0;
      const int i0 = 0, d3 = 3;
      const struct {
        const char *name;
        hid_t type;
        const void *val;
      } attrs[] = {{"time", H5T_NATIVE_DOUBLE, &t}, {"step", H5T_NATIVE_INT, &i0}, {"dim", H5T_NATIVE_INT, &d3}};
      for (const auto &a : attrs) {
        const hid_t at = H5Acreate2(f, a.name, a.type, sp, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(at, a.type, a.val);
        H5Aclose(at);
      }
      const hid_t g = H5Gcreate2(f, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const hsize_t n = 4;
      const hid_t sn = H5Screate_simple(1, &n, nullptr);
      const hid_t ds = H5Dcreate2(g, "m", H5T_IEEE_F64LE, sn, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const double mv[4] = {1, 2, 3, 4};
      H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, mv);
      H5Dclose(ds);
      H5Sclose(sn);
      H5Gclose(g);
      H5Sclose(sp);
      H5Fclose(f);
    }
    PetscCallMPI(MPI_Barrier(g_comm));
    ierr = TryRead(noid, &d, &msg);
    Check(ierr == PETSC_ERR_FILE_UNEXPECTED, "HDF5 file without /particles/id gives PETSC_ERR_FILE_UNEXPECTED (got " +
                                                 std::to_string(ierr) + ")");
    Check(FileContains(msg, noid) && FileContains(msg, "/particles/id"),
          "no-id message names the file and /particles/id: " + msg);

    // Valid HDF5 with nothing in it: lacks the root attributes.
    const std::string empty = dir + "/empty.h5";
    if (g_rank == 0) H5Fclose(H5Fcreate(empty.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    PetscCallMPI(MPI_Barrier(g_comm));
    ierr = TryRead(empty, &d, &msg);
    Check(ierr == PETSC_ERR_FILE_UNEXPECTED && FileContains(msg, "time"),
          "HDF5 file without root attributes gives PETSC_ERR_FILE_UNEXPECTED naming 'time': " + msg);

    // A write with duplicate ids fails on every rank (and does not hang).
    std::vector<PetscInt64> dup(ids);
    if (g_rank == 0) dup[0] = dup[1];
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
    ierr = WriteSnapshot(g_comm, dir + "/dup.h5", meta, nlocal, dup.data(), fields);
    PetscCall(PetscPopErrorHandler());
    Check(ierr != 0, "WriteSnapshot with duplicate ids fails collectively");

    const ssize_t open_ids = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
    Check(open_ids == 0, "no HDF5 handles left open after the error paths (" + std::to_string(open_ids) + ")");

    if (g_rank == 0) {
      for (const std::string &f : {h5path, xmfpath, garbage, noid, empty, dir + "/dup.h5"}) std::remove(f.c_str());
      rmdir(dir.c_str());
    }
  }

  if (g_rank == 0) std::printf("snapshot_io: %d passed, %d failed\n", g_pass, g_fail);
  const int rc = g_fail ? 1 : 0;
  PetscCall(PetscFinalize());
  return rc;
}
