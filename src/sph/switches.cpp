#include "sph/switches.hpp"

#include <cmath>

namespace spmhd {

void ViscosityRegisterSlots(const Params &par, StateLayout *lay) {
  if (par.av_switch == AvSwitch::MM97) lay->ialpha = lay->Add("alpha", 1);
}

PetscReal ViscosityInitialAlpha(const Params &par) {
  return par.av_switch == AvSwitch::None ? par.av_alpha : par.av_alpha_min;
}

PetscReal ViscosityAlpha(const Params &par, const StateLayout &lay, const PetscReal *s, const PetscReal *a) {
  switch (par.av_switch) {
    case AvSwitch::None: return par.av_alpha;
    case AvSwitch::MM97: return s[lay.ialpha];
    case AvSwitch::CD10: return a[aAlphaCD];
  }
  return par.av_alpha;
}

void ViscosityRates(const Params &par, const StateLayout &lay, const LocalParticles &lp, PetscReal *rates) {
  if (par.av_switch != AvSwitch::MM97) return;
  for (PetscInt i = 0; i < lp.nown; ++i) {
    if (lp.Q(i, qFlag) != 0) continue;
    const PetscReal alpha = lp.S[i * lay.nvar + lay.ialpha];
    const PetscReal tau = lp.Q(i, qH) / (par.av_tau * std::max(lp.Q(i, qCs), PETSC_SMALL));
    const PetscReal source = std::max(-lp.Q(i, qDivv), (PetscReal)0) * (par.av_alpha - alpha);
    rates[i * lay.nvar + lay.ialpha] = -(alpha - par.av_alpha_min) / tau + source;
  }
}

void ViscosityPostStep(const Params &par, PetscInt n, PetscReal dt, const PetscReal *divv, const PetscReal *curlv,
                       const PetscReal *cs, const PetscReal *h, PetscInt naux, PetscReal *aux) {
  if (par.av_switch != AvSwitch::CD10 || dt <= 0) return;
  for (PetscInt i = 0; i < n; ++i) {
    PetscReal *a = aux + i * naux;
    const PetscReal ddivv = (divv[i] - a[aDivvPrev]) / dt;
    const PetscReal d2 = divv[i] * divv[i], c2 = curlv[i] * curlv[i];
    const PetscReal xi = d2 / (d2 + c2 + 1e-30);
    const PetscReal A = xi * std::max(-ddivv, (PetscReal)0);
    const PetscReal h2A = h[i] * h[i] * A;
    const PetscReal cc = std::max(cs[i], PETSC_SMALL);
    PetscReal aloc = par.av_alpha * h2A / (h2A + cc * cc);
    // A converging flow (div v < 0) keeps at least alpha_min; the floor applies everywhere.
    aloc = std::max(aloc, par.av_alpha_min);
    const PetscReal tau = h[i] / (par.av_tau * cc);
    a[aAlphaCD] = (aloc >= a[aAlphaCD]) ? aloc : aloc + (a[aAlphaCD] - aloc) * std::exp(-dt / tau);
    a[aAlphaLoc] = aloc;
    a[aDivvPrev] = divv[i];
  }
}

}  // namespace spmhd
