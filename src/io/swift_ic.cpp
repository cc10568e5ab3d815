// Reader of initial conditions in the SWIFT HDF5 layout (see swift_ic.hpp): the header checks on
// every rank, then each rank reads an even block of rows of every dataset collectively.
#include "io/swift_ic.hpp"

#include "io/h5util.hpp"

namespace spmhd::io {
namespace {

// Values of the numeric attribute `name` of group /grp (at most 16) as doubles; *found is false when
// it is absent.
PetscErrorCode ReadAttrValues(MPI_Comm comm, const std::string &path, hid_t loc, const char *grp, const std::string &name,
                              std::vector<double> *vals, PetscBool *found) {
  PetscFunctionBegin;
  const std::string where = std::string("/") + grp + " attribute " + name;
  *found = PETSC_FALSE;
  const htri_t exists = H5Aexists(loc, name.c_str());
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, exists, path, "checking for %s", where.c_str());
  if (!exists) PetscFunctionReturn(0);
  H5Id attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, attr.get(), path, "opening %s", where.c_str());
  H5Id type(H5Aget_type(attr.get()), H5Tclose), space(H5Aget_space(attr.get()), H5Sclose);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, type.get() < 0 || space.get() < 0 ? -1 : 0, path, "inspecting %s", where.c_str());
  const H5T_class_t cls = H5Tget_class(type.get());
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  PetscCheck((cls == H5T_INTEGER || cls == H5T_FLOAT) && n >= 1 && n <= 16, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-ic_file %s: %s is not a number or a short list of numbers", path.c_str(), where.c_str());
  vals->assign((size_t)n, 0.0);
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, H5Aread(attr.get(), H5T_NATIVE_DOUBLE, vals->data()), path, "reading %s",
               where.c_str());
  *found = PETSC_TRUE;
  PetscFunctionReturn(0);
}

// One /PartType0 dataset: its name, columns, whether the layout requires it, and where it goes.
struct Column {
  const char *name;
  int ncomp;
  bool required;
  std::vector<PetscReal> *dst;  // nullptr: ParticleIDs (int64)
};

}  // namespace

PetscErrorCode ReadSwiftIC(MPI_Comm comm, const std::string &path, PetscBool particles, SwiftIC *ic) {
  PetscMPIInt rank, size;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  H5ErrorSilencer silence;
  H5Id file;
  PetscCall(OpenForReading(comm, path, "-ic_file", &file));
  SwiftIC out;

  // Header.
  H5Id header, runtime, parts;
  PetscBool found;
  PetscCall(OpenIfType(comm, path, file.get(), "Header", H5I_GROUP, &header, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: group /Header is missing", path.c_str());
  std::vector<double> a;
  PetscCall(ReadAttrValues(comm, path, header.get(), "Header", "BoxSize", &a, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: /Header attribute BoxSize is missing", path.c_str());
  PetscCheck(a.size() == 1 || a.size() == 3, comm, PETSC_ERR_FILE_UNEXPECTED,
             "-ic_file %s: /Header attribute BoxSize has %d values (expected 1 or 3)", path.c_str(), (int)a.size());
  for (int d = 0; d < 3; ++d) out.box[d] = a[a.size() == 1 ? 0 : d];
  PetscCall(ReadAttrValues(comm, path, header.get(), "Header", "Dimension", &a, &found));
  if (found) {
    PetscCheck(a.size() == 1 && (a[0] == 1 || a[0] == 2 || a[0] == 3), comm, PETSC_ERR_FILE_UNEXPECTED,
               "-ic_file %s: /Header attribute Dimension must be 1, 2 or 3", path.c_str());
    out.dim = (PetscInt)a[0];
  }
  PetscCall(ReadAttrValues(comm, path, header.get(), "Header", "Flag_Entropy_ICs", &a, &found));
  for (size_t k = 0; found && k < a.size(); ++k)
    PetscCheck(a[k] == 0, comm, PETSC_ERR_SUP,
               "-ic_file %s: /Header attribute Flag_Entropy_ICs is set (InternalEnergy holds entropy): give the specific internal energy",
               path.c_str());
  PetscInt64 numpart = -1;
  PetscCall(ReadAttrValues(comm, path, header.get(), "Header", "NumPart_Total", &a, &found));
  if (found) {
    numpart = (PetscInt64)a[0];
    PetscCall(ReadAttrValues(comm, path, header.get(), "Header", "NumPart_Total_HighWord", &a, &found));
    if (found) numpart += (PetscInt64)a[0] << 32;
  }
  PetscCall(OpenIfType(comm, path, file.get(), "RuntimePars", H5I_GROUP, &runtime, &found));
  if (found) {
    PetscCall(ReadAttrValues(comm, path, runtime.get(), "RuntimePars", "PeriodicBoundariesOn", &a, &found));
    PetscCheck(!found || a[0] != 0, comm, PETSC_ERR_SUP,
               "-ic_file %s: /RuntimePars attribute PeriodicBoundariesOn is 0: -setup file runs periodic boxes only", path.c_str());
  }

  // Particle datasets: presence, shape and rows (Coordinates first: it sets N).
  PetscCall(OpenIfType(comm, path, file.get(), "PartType0", H5I_GROUP, &parts, &found));
  PetscCheck(found, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: group /PartType0 is missing", path.c_str());
  const Column cols[] = {{"Coordinates", 3, true, &out.x},           {"Velocities", 3, true, &out.v},
                         {"Masses", 1, true, &out.m},                {"InternalEnergy", 1, true, &out.u},
                         {"SmoothingLength", 1, true, &out.h},       {"ParticleIDs", 1, true, nullptr},
                         {"MagneticFluxDensities", 3, false, &out.B}, {"MagneticVectorPotentials", 3, false, &out.A}};
  H5Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, dxpl.get(), path, "creating transfer property list");
  SPMHD_H5CALL(comm, PETSC_ERR_LIB, H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE), path, "selecting collective transfers");
  PetscInt64 start = 0, count = 0;
  for (const Column &c : cols) {
    const std::string dname = std::string("/PartType0/") + c.name;
    H5Id dset;
    PetscCall(OpenIfType(comm, path, parts.get(), c.name, H5I_DATASET, &dset, &found));
    PetscCheck(found || !c.required, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: dataset %s is missing", path.c_str(), dname.c_str());
    if (!found) continue;
    H5Id space(H5Dget_space(dset.get()), H5Sclose), type(H5Dget_type(dset.get()), H5Tclose);
    SPMHD_H5CALL(comm, PETSC_ERR_FILE_UNEXPECTED, space.get() < 0 || type.get() < 0 ? -1 : 0, path, "inspecting %s", dname.c_str());
    const H5T_class_t cls = H5Tget_class(type.get());
    PetscCheck(cls == H5T_INTEGER || cls == H5T_FLOAT, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: dataset %s is not numeric",
               path.c_str(), dname.c_str());
    const int nd = H5Sget_simple_extent_ndims(space.get());
    hsize_t dims[2] = {0, 1};
    PetscCheck(nd >= 1 && nd <= 2 && H5Sget_simple_extent_dims(space.get(), dims, nullptr) >= 0, comm, PETSC_ERR_FILE_UNEXPECTED,
               "-ic_file %s: dataset %s has rank %d (expected 1 or 2)", path.c_str(), dname.c_str(), nd);
    PetscCheck((int)dims[1] == c.ncomp && (nd == 2 || c.ncomp == 1), comm, PETSC_ERR_FILE_UNEXPECTED,
               "-ic_file %s: dataset %s has %d columns (expected %d)", path.c_str(), dname.c_str(), nd == 2 ? (int)dims[1] : 1, c.ncomp);
    if (c.dst == &out.x) {
      out.nglobal = (PetscInt64)dims[0];
      PetscCheck(out.nglobal > 0, comm, PETSC_ERR_FILE_UNEXPECTED, "-ic_file %s: dataset %s has no rows", path.c_str(), dname.c_str());
      PetscCheck(numpart < 0 || numpart == out.nglobal, comm, PETSC_ERR_FILE_UNEXPECTED,
                 "-ic_file %s: dataset %s has %" PetscInt64_FMT " rows but /Header attribute NumPart_Total says %" PetscInt64_FMT,
                 path.c_str(), dname.c_str(), out.nglobal, numpart);
      BlockRange(out.nglobal, size, rank, &start, &count);
      PetscCall(PetscIntCast(count, &out.nlocal));
    }
    PetscCheck((PetscInt64)dims[0] == out.nglobal, comm, PETSC_ERR_FILE_UNEXPECTED,
               "-ic_file %s: dataset %s has %" PetscInt64_FMT " rows but /PartType0/Coordinates has %" PetscInt64_FMT, path.c_str(),
               dname.c_str(), (PetscInt64)dims[0], out.nglobal);
    if (c.dst == &out.B) out.has_B = PETSC_TRUE;
    if (c.dst == &out.A) out.has_A = PETSC_TRUE;
    if (!particles) continue;
    if (c.dst) {
      c.dst->assign((size_t)count * c.ncomp, 0);
      PetscCall(ReadRows(comm, path, dset.get(), dname, RealMemType(), c.ncomp, start, count, c.dst->data(), dxpl.get()));
    } else {
      out.id.assign((size_t)count, 0);
      PetscCall(ReadRows(comm, path, dset.get(), dname, H5T_NATIVE_INT64, 1, start, count, out.id.data(), dxpl.get()));
    }
  }
  for (H5Id *o : {&dxpl, &parts, &runtime, &header}) (void)o->Close();  // no open objects left: the file closes
  SPMHD_H5CALL(comm, PETSC_ERR_FILE_READ, file.Close(), path, "closing the file");
  *ic = std::move(out);
  PetscFunctionReturn(0);
}

}  // namespace spmhd::io
