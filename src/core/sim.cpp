#include "core/sim.hpp"

namespace spmhd {

PetscErrorCode Sim::SetEtaFunction(EtaFunction f, void *ctx) {
  PetscFunctionBegin;
  rhs_.SetEtaFunction(f, ctx);
  PetscCall(st_.ChooseResistScheme());
  PetscFunctionReturn(0);
}

}  // namespace spmhd
