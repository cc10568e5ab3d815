// Initial conditions in the SWIFT layout (GADGET-2 type-3 HDF5, as SWIFT's examples/ scripts write
// them): /Header attributes BoxSize (one value: a cube) and optionally Dimension, NumPart_Total,
// Flag_Entropy_ICs; /RuntimePars attribute PeriodicBoundariesOn (optional); /PartType0 datasets
// Coordinates, Velocities (N x 3), Masses, InternalEnergy, SmoothingLength, ParticleIDs (N), and
// optionally MagneticFluxDensities, MagneticVectorPotentials (N x 3). Any numeric type is read
// (converted to PetscReal, ParticleIDs to int64).
#pragma once
#include <petscsys.h>

#include <string>
#include <vector>

namespace spmhd::io {

struct SwiftIC {
  PetscInt64 nglobal = 0;      // rows of /PartType0/Coordinates
  PetscInt dim = 0;            // /Header attribute Dimension (0: absent)
  double box[3] = {0, 0, 0};   // /Header attribute BoxSize
  PetscBool has_B = PETSC_FALSE, has_A = PETSC_FALSE;  // MagneticFluxDensities, MagneticVectorPotentials present
  // Filled when the particles are read: this rank's even block of rows, 3 values per row for x, v, B, A.
  PetscInt nlocal = 0;
  std::vector<PetscInt64> id;
  std::vector<PetscReal> x, v, m, u, h, B, A;
};

// Collective. Reads the header and checks every dataset's presence, shape and row count; with
// particles also reads this rank's block of rows. A missing file, group, attribute or dataset, a
// wrong shape, a row count that differs from Coordinates (or from NumPart_Total), entropy initial
// conditions (Flag_Entropy_ICs) or PeriodicBoundariesOn = 0 is an error whose one-line message
// names the dataset or attribute and the file.
PetscErrorCode ReadSwiftIC(MPI_Comm comm, const std::string &path, PetscBool particles, SwiftIC *ic);

}  // namespace spmhd::io
