// Totals of a run at one state (diagnostics.csv rows): energies, momentum, div B statistics.
#pragma once
#include <petscvec.h>

#include "core/model.hpp"
#include "rhs/rhs.hpp"

namespace spmhd {

struct Diagnostics {
  PetscReal ekin = 0, eint = 0, emag = 0, etot = 0, p[3] = {0, 0, 0}, divB_mean = 0, divB_max = 0;
  PetscReal eclean = 0;  // cleaning energy sum m psi^2/(2 mu0 c_h^2 rho) (Tricco, Price & Bate 2016)
};

// E_kin, E_int and momentum from the state U; with MHD, E_mag = sum m B^2/(2 mu0 rho), the
// cleaning energy and h|div B|/|B| from a density pass at U.
PetscErrorCode ComputeDiagnostics(Model &m, Rhs &rhs, Vec U, Diagnostics *d);

}  // namespace spmhd
