// Hands the particles of a SWIFT-layout file to the module through SpmhdSetParticles on a
// deliberately uneven distribution (rank r takes rows with row % size == size - 1 - r, in reverse
// order), then runs it like the driver (SpmhdRun with the module's options). The snapshots must
// equal those of -setup file -ic_file F (tests/ic/ic.sh compares them).
//   mpiexec -n N api_particles -api_ic F.h5 [module options]
#include <algorithm>
#include <vector>

#include "io/swift_ic.hpp"
#include "spmhd/spmhd.hpp"

int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  char path[PETSC_MAX_PATH_LEN] = "";
  PetscBool set;
  PetscCall(PetscOptionsGetString(nullptr, nullptr, "-api_ic", path, sizeof(path), &set));
  PetscCheck(set, PETSC_COMM_WORLD, PETSC_ERR_ARG_WRONG, "api_particles needs -api_ic F.h5");
  PetscMPIInt rank, size;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCallMPI(MPI_Comm_size(PETSC_COMM_WORLD, &size));
  spmhd::io::SwiftIC f;  // every row on every rank
  PetscCall(spmhd::io::ReadSwiftIC(PETSC_COMM_SELF, path, PETSC_TRUE, &f));
  std::vector<PetscInt64> id;
  std::vector<PetscReal> x, v, m, u, h, B, A;
  for (PetscInt64 r = f.nglobal - 1; r >= 0; --r) {
    if (r % size != size - 1 - rank) continue;
    id.push_back(f.id[r]);
    m.push_back(f.m[r]);
    u.push_back(f.u[r]);
    h.push_back(f.h[r]);
    for (int d = 0; d < 3; ++d) {
      x.push_back(f.x[3 * r + d]);
      v.push_back(f.v[3 * r + d]);
      B.push_back(f.B[3 * r + d]);
      A.push_back(f.A[3 * r + d]);
    }
  }
  SpmhdParticles p = {};
  p.dim = f.dim;
  for (int d = 0; d < 3; ++d) p.hi[d] = f.box[d];
  p.n = (PetscInt)m.size();
  p.id = id.data();
  p.x = x.data();
  p.v = v.data();
  p.m = m.data();
  p.u = u.data();
  p.h = h.data();
  p.B = B.data();
  p.A = A.data();
  Spmhd s;
  PetscCall(SpmhdCreate(PETSC_COMM_WORLD, &s));
  PetscCall(SpmhdSetParticles(s, &p));
  PetscCall(SpmhdSetFromOptions(s));
  PetscCall(SpmhdSetUp(s));
  PetscCall(SpmhdRun(s));
  PetscCall(SpmhdDestroy(&s));
  PetscCall(PetscFinalize());
  return 0;
}
