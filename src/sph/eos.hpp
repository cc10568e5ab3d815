// Equations of state: adiabatic P = (gamma - 1) rho u, c = sqrt(gamma P / rho); isothermal P = c_s^2 rho.
#pragma once
#include <cmath>

#include "core/context.hpp"

namespace spmhd {

inline void EosPressure(const Params &par, PetscReal rho, PetscReal u, PetscReal *P, PetscReal *c) {
  if (par.eos == Eos::Adiabatic) {
    *P = (par.gamma - 1.0) * rho * u;
    *c = std::sqrt(par.gamma * (par.gamma - 1.0) * std::max(u, (PetscReal)0));
  } else {
    *P = par.cs_iso * par.cs_iso * rho;
    *c = par.cs_iso;
  }
}

}  // namespace spmhd
