#include "core/events.hpp"

namespace spmhd {

LogEvents ev;

PetscErrorCode RegisterLogEvents() {
  PetscFunctionBegin;
  if (ev.rhs) PetscFunctionReturn(0);
  PetscClassId cid;
  PetscCall(PetscClassIdRegister("spmhd", &cid));
  PetscCall(PetscLogEventRegister("SpmhdRHS", cid, &ev.rhs));
  PetscCall(PetscLogEventRegister("SpmhdHalo", cid, &ev.halo));
  PetscCall(PetscLogEventRegister("SpmhdNeighbours", cid, &ev.neighbours));
  PetscCall(PetscLogEventRegister("SpmhdDensity", cid, &ev.density));
  PetscCall(PetscLogEventRegister("SpmhdForce", cid, &ev.force));
  PetscCall(PetscLogEventRegister("SpmhdMigrate", cid, &ev.migrate));
  PetscCall(PetscLogEventRegister("SpmhdOutput", cid, &ev.output));
  PetscCall(PetscLogEventRegister("SpmhdResistAsm", cid, &ev.resist_assemble));
  PetscCall(PetscLogEventRegister("SpmhdResistSolve", cid, &ev.resist_solve));
  PetscCall(PetscLogEventRegister("SpmhdActiveSet", cid, &ev.active_set));
  PetscCall(PetscLogEventRegister("SpmhdSubstep", cid, &ev.substep));
  PetscCall(PetscLogEventRegister("SpmhdLimiter", cid, &ev.limiter));
  PetscCall(PetscLogStageRegister("SPMHD implicit", &ev.stage_resist));
  PetscCall(PetscLogStageRegister("SPMHD neighbours", &ev.stage_neighbours));
  PetscCall(PetscLogStageRegister("SPMHD density", &ev.stage_density));
  PetscCall(PetscLogStageRegister("SPMHD force", &ev.stage_force));
  PetscCall(PetscLogStageRegister("SPMHD steps", &ev.stage_step));
  PetscCall(PetscLogStageRegister("SPMHD I/O", &ev.stage_io));
  PetscFunctionReturn(0);
}

}  // namespace spmhd
