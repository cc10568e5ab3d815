// The time loop: one TS step at a time with dt from the Courant and force criteria of the last
// step's RHS evaluations, then the per-step switch update, diagnostics, migration (TS reset when
// local sizes change), the halo rebuild, snapshots and the progress line.
#include <petsctime.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/sim.hpp"
#include "integrators/arkode.hpp"
#include "integrators/leapfrog.hpp"
#include "integrators/ts_options.hpp"
#include "io/snapshot.hpp"
#include "kinematic/kinematic.hpp"
#include "mhd/mhd.hpp"
#include "mhd/potentials.hpp"
#include "sph/switches.hpp"

namespace spmhd {

namespace {
PetscErrorCode RHSFunction(TS ts, PetscReal t, Vec U, Vec F, void *ctx) {
  PetscFunctionBegin;
  PetscCall(((Sim *)ctx)->ComputeRHS(t, U, F));
  PetscFunctionReturn(0);
}

// IMEX split for TS ARKIMEX: F(t, U, Udot) = Udot - eta Laplacian(B) and its Jacobian shift I - L.
PetscErrorCode IFunction(TS ts, PetscReal t, Vec U, Vec Udot, Vec F, void *ctx) {
  PetscFunctionBegin;
  PetscCall(((Sim *)ctx)->ComputeResistiveRHS(U, F));
  PetscCall(VecAYPX(F, -1.0, Udot));
  PetscFunctionReturn(0);
}

PetscErrorCode IJacobian(TS ts, PetscReal t, Vec U, Vec Udot, PetscReal shift, Mat A, Mat P, void *ctx) {
  PetscFunctionBegin;
  PetscCall(((Sim *)ctx)->AssembleResistive(U, shift, 1.0, P));
  if (A != P) {
    PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode MakeDir(MPI_Comm comm, const std::string &dir) {
  PetscFunctionBegin;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int ok = 1;
  if (!rank) {
    std::string path;
    for (size_t i = 0; i <= dir.size(); ++i) {
      if (i == dir.size() || dir[i] == '/') {
        if (!path.empty()) mkdir(path.c_str(), 0755);
      }
      if (i < dir.size()) path += dir[i];
    }
    struct stat st;
    ok = (stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) ? 1 : 0;
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm));
  PetscCheck(ok, comm, PETSC_ERR_FILE_OPEN, "-output_dir: cannot create directory %s", dir.c_str());
  PetscFunctionReturn(0);
}
}  // namespace

PetscErrorCode Sim::Migrate() {
  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(ev.migrate, 0, 0, 0, 0));
  PetscBool changed;
  PetscCall(store_.Migrate(&changed));
  if (changed && ts_) PetscCall(TSReset(ts_));
  PetscCall(PetscLogEventEnd(ev.migrate, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::AttachTS() {
  PetscFunctionBegin;
  if (ctl_.integrator == "ts") PetscCall(TSCheckType(ts_, rs_.imex));
  PetscCall(TSSetRHSFunction(ts_, nullptr, RHSFunction, this));
  if (rs_.imex && ctl_.integrator == "ts") PetscCall(TSSetIFunction(ts_, nullptr, IFunction, this));
  PetscCall(TSSetMaxSteps(ts_, PETSC_MAX_INT));
  PetscCall(TSSetMaxTime(ts_, 1e300));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::SetUpTS(TS ts) {
  PetscFunctionBegin;
  PetscCheck(ts_, comm_, PETSC_ERR_ORDER, "SpmhdSetUpTS() needs SpmhdSetFromOptions() first");
  PetscCall(PetscObjectReference((PetscObject)ts));
  PetscCall(TSDestroy(&ts_));
  ts_ = ts;
  PetscCall(AttachTS());
  PetscFunctionReturn(0);
}

// F(y_0) into the swarm field "rate": sets the first dt and the leapfrog's starting rate.
PetscErrorCode Sim::Start() {
  PetscFunctionBegin;
  if (started_) PetscFunctionReturn(0);
  PetscCheck(store_.swarm, comm_, PETSC_ERR_ORDER, "SpmhdSetUp() must come before the first step");
  Vec U, Rv;
  dt_next_ = 0;
  PetscCall(BuildHalo());
  PetscCall(CreateStateVec(&U));
  PetscCall(DMSwarmCreateGlobalVectorFromField(store_.swarm, fields::kRate, &Rv));
  dt_stage_min_ = PETSC_MAX_REAL;
  PetscCall(ComputeRHS(time_, U, Rv));
  PetscCall(DMSwarmDestroyGlobalVectorFromField(store_.swarm, fields::kRate, &Rv));
  PetscCall(DestroyStateVec(&U));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dt_stage_min_, 1, MPIU_REAL, MPI_MIN, comm_));
  dt_next_ = dt_stage_min_;
  started_ = PETSC_TRUE;
  PetscFunctionReturn(0);
}

// One step of at most dt (ARKODE's error controller may take less: dt_last_ is the step taken),
// the implicit Ohmic substep when it is split off, the switch update, migration and the halo.
PetscErrorCode Sim::Advance(PetscReal dt) {
  PetscFunctionBegin;
  if (ark_) PetscCall(StepArkode(dt, time_ + dt));
  else PetscCall(StepTS(dt));
  dt = dt_last_;
  if (rs_.split) PetscCall(ResistSubstep(dt));
  PetscCall(PostStep(dt));
  PetscCall(Migrate());
  PetscCall(BuildHalo());  // for the next step and for whatever reads the particles before it
  if (par_.mhd.smooth_every > 0 && step_ % par_.mhd.smooth_every == 0) PetscCall(SmoothMagneticField());
  PetscFunctionReturn(0);
}

// One step of the TS on the zero-copy state Vec.
PetscErrorCode Sim::StepTS(PetscReal dt) {
  PetscFunctionBegin;
  Vec U, R = nullptr;
  PetscCall(CreateStateVec(&U));
  PetscBool lf;
  PetscCall(PetscObjectTypeCompare((PetscObject)ts_, TSLEAPFROG, &lf));
  if (lf) {
    PetscCall(TSLeapfrogSetLayout(ts_, lay_.nvar, lay_.ix, lay_.iv, par_.dim));
    PetscCall(DMSwarmCreateGlobalVectorFromField(store_.swarm, fields::kRate, &R));
    PetscCall(TSLeapfrogSetRate(ts_, R));
  }
  if (rs_.imex) {
    // The Jacobian's local size follows the particles (TSReset after a size change drops it).
    PetscInt n, m = -1;
    PetscCall(VecGetLocalSize(U, &n));
    if (Jts_) PetscCall(MatGetLocalSize(Jts_, &m, nullptr));
    if (m != n) {
      PetscCall(MatDestroy(&Jts_));
      PetscCall(MatCreate(comm_, &Jts_));
      PetscCall(MatSetSizes(Jts_, n, n, PETSC_DETERMINE, PETSC_DETERMINE));
      PetscCall(MatSetType(Jts_, MATAIJ));
      PetscCall(TSSetIJacobian(ts_, Jts_, Jts_, IJacobian, this));
    }
  }
  PetscCall(TSSetSolution(ts_, U));
  PetscCall(TSSetTime(ts_, time_));
  PetscCall(TSSetTimeStep(ts_, dt));
  PetscCall(TSSetStepNumber(ts_, step_));
  dt_stage_min_ = PETSC_MAX_REAL;
  PetscCall(TSStep(ts_));
  TSConvergedReason reason;
  PetscCall(TSGetConvergedReason(ts_, &reason));
  PetscCheck(reason >= 0, comm_, PETSC_ERR_CONV_FAILED, "TS step %" PetscInt_FMT " failed (%s)", step_, TSConvergedReasons[reason]);
  PetscCall(TSGetTime(ts_, &time_));
  PetscReal dt_used;
  PetscCall(TSGetTimeStep(ts_, &dt_used));
  if (lf) {
    PetscCall(TSLeapfrogSetRate(ts_, nullptr));
    PetscCall(DMSwarmDestroyGlobalVectorFromField(store_.swarm, fields::kRate, &R));
  }
  PetscCall(DestroyStateVec(&U));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dt_stage_min_, 1, MPIU_REAL, MPI_MIN, comm_));
  dt_next_ = dt_stage_min_;
  dt_last_ = dt;
  ++step_;
  PetscFunctionReturn(0);
}

// One ARKODE step (it may take less than dt when its error controller asks for it).
PetscErrorCode Sim::StepArkode(PetscReal dt, PetscReal t_stop) {
  PetscFunctionBegin;
  Vec U;
  PetscCall(CreateStateVec(&U));
  dt_stage_min_ = PETSC_MAX_REAL;
  PetscReal t_new;
  PetscCall(ark_->Step(U, time_, dt, t_stop, &t_new));
  PetscCall(DestroyStateVec(&U));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dt_stage_min_, 1, MPIU_REAL, MPI_MIN, comm_));
  dt_next_ = dt_stage_min_;
  dt_last_ = t_new - time_;
  time_ = t_new;
  ++step_;
  PetscFunctionReturn(0);
}

// Relative L1 and L2 errors of B against the setup's exact field at the current time.
PetscErrorCode Sim::ExactError() {
  PetscFunctionBegin;
  if (!exact_B_ || !par_.mhd.on) PetscFunctionReturn(0);
  Vec U;
  PetscCall(CreateStateVec(&U));
  PetscCall(Density(U));
  PetscCall(DestroyStateVec(&U));
  PetscReal loc[4] = {0, 0, 0, 0};  // sum |dB|, sum |Be|, sum |dB|^2, sum |Be|^2 (weights m/rho)
  for (PetscInt p = 0; p < lp_.nown; ++p) {
    if (lp_.Q(p, qFlag) != 0) continue;
    PetscReal Be[3];
    exact_B_(lp_.X(p), time_, Be);
    const PetscReal w = lp_.Q(p, qM) / lp_.Q(p, qRho), *B = lp_.Bv(p);
    PetscReal e2 = 0, b2 = 0;
    for (int d = 0; d < 3; ++d) {
      e2 += (B[d] - Be[d]) * (B[d] - Be[d]);
      b2 += Be[d] * Be[d];
    }
    loc[0] += w * std::sqrt(e2);
    loc[1] += w * std::sqrt(b2);
    loc[2] += w * e2;
    loc[3] += w * b2;
  }
  PetscReal g[4];
  PetscCallMPI(MPI_Allreduce(loc, g, 4, MPIU_REAL, MPI_SUM, comm_));
  PetscCall(PetscPrintf(comm_, "B error against the exact solution at t = %.10g: relative L1 %.6e, relative L2 %.6e\n", (double)time_,
                        (double)(g[1] > 0 ? g[0] / g[1] : 0), (double)(g[3] > 0 ? std::sqrt(g[2] / g[3]) : 0)));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::PostStep(PetscReal dt) {
  PetscFunctionBegin;
  if (par_.kin.flow != KinematicFlow::None) {
    // the state's v follows the prescribed flow at the new positions (output, diagnostics, leapfrog drift)
    SwarmField<PetscReal> st;
    PetscInt n;
    PetscCall(store_.LocalSize(&n));
    PetscCall(st.Get(store_.swarm, fields::kState));
    KinematicSetVelocities(par_.kin, lay_, n, st.data());
    PetscCall(st.Restore());
  }
  if (par_.av_switch == AvSwitch::CD10) {
    SwarmField<PetscReal> aux;
    PetscCall(aux.Get(store_.swarm, fields::kAux));
    ViscosityPostStep(par_, (PetscInt)divv_last_.size(), dt, divv_last_.data(), lp_.curlv.data(), cs_last_.data(), h_last_.data(),
                      aux.data());
    PetscCall(aux.Restore());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::AppendDiagnostics(PetscReal dt) {
  PetscFunctionBegin;
  Vec U;
  Diagnostics dg;
  PetscCall(CreateStateVec(&U));
  PetscCall(ComputeDiagnostics(U, &dg));
  PetscCall(DestroyStateVec(&U));
  if (ctl_.fit_growth_from >= 0) emag_history_.emplace_back(time_, dg.emag);
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  if (!rank) {
    const std::string path = ctl_.output_dir + "/diagnostics.csv";
    FILE *fp = std::fopen(path.c_str(), "a");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot append to %s", path.c_str());
    std::fprintf(fp, "%" PetscInt_FMT ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", step_,
                 (double)time_, (double)dt, (double)dg.ekin, (double)dg.eint, (double)dg.emag, (double)dg.etot, (double)dg.p[0],
                 (double)dg.p[1], (double)dg.p[2], (double)dg.divB_mean, (double)dg.divB_max, (double)dg.eclean);
    std::fclose(fp);
  }
  PetscFunctionReturn(0);
}

// -fit_growth_from T: least-squares line ln E_mag = a + s t through the diagnostics rows with t >= T
// (the growth rate of E_mag, twice that of |B|), printed on one line.
PetscErrorCode Sim::ReportGrowthRate() {
  PetscFunctionBegin;
  PetscReal n = 0, st = 0, sy = 0, stt = 0, sty = 0, t1 = 0;
  for (const auto &te : emag_history_) {
    if (te.first < ctl_.fit_growth_from || !(te.second > 0)) continue;
    const PetscReal t = te.first, y = std::log(te.second);
    n += 1;
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
    t1 = t;
  }
  const PetscReal det = n * stt - st * st;
  PetscCheck(n >= 2 && det > 0, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-fit_growth_from %g: fewer than two diagnostics rows with t >= %g and E_mag > 0 to fit", (double)ctl_.fit_growth_from,
             (double)ctl_.fit_growth_from);
  const PetscReal s = (n * sty - st * sy) / det;
  PetscCall(PetscPrintf(comm_, "growth rate of E_mag: s = %.6g (fit from t = %g to %g, %d points)\n", (double)s, (double)ctl_.fit_growth_from,
                        (double)t1, (int)n));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::Progress(double wall_start, PetscReal dt, PetscBool force) {
  PetscFunctionBegin;
  if (ctl_.quiet) PetscFunctionReturn(0);
  if (!force && step_ % ctl_.progress_every) PetscFunctionReturn(0);
  PetscLogDouble now;
  PetscCall(PetscTime(&now));
  const double elapsed = now - wall_start;
  const double frac = ctl_.t_final > 0 ? std::min(1.0, (double)(time_ / ctl_.t_final)) : 1.0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0;
  PetscCall(PetscPrintf(comm_, "step %7" PetscInt_FMT "  t = %-12.6g  dt = %-11.4e  %5.1f%%  %7.2f steps/s  ETA %8.1f s\n", step_,
                        (double)time_, (double)dt, 100 * frac, elapsed > 0 ? step_ / elapsed : 0.0, eta));
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::WriteOutput(PetscInt index) {
  PetscFunctionBegin;
  char name[64];
  std::snprintf(name, sizeof(name), "snap_%05d.h5", (int)index);
  PetscCall(WriteSnapshot(ctl_.output_dir + "/" + name));
  PetscFunctionReturn(0);
}

// Snapshot of the current swarm state: output fields from a fresh density pass, plus the
// restart group (h guesses, switch state, leapfrog rate, dt) so a restart continues bit for bit.
PetscErrorCode Sim::WriteSnapshot(const std::string &path) {
  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(ev.stage_io));
  PetscCall(PetscLogEventBegin(ev.output, 0, 0, 0, 0));
  Vec U;
  PetscCall(CreateStateVec(&U));
  PetscCall(Density(U));
  const PetscInt n = lp_.nown, nv = lay_.nvar;
  const PetscScalar *u;
  PetscCall(VecGetArrayRead(U, &u));
  std::vector<PetscReal> x(3 * n), v(3 * n), m(n), h(n), rho(n), uu(n), P(n);
  for (PetscInt p = 0; p < n; ++p) {
    for (int d = 0; d < 3; ++d) {
      x[3 * p + d] = u[p * nv + lay_.ix + d];
      v[3 * p + d] = u[p * nv + lay_.iv + d];
    }
    m[p] = lp_.Q(p, qM);
    h[p] = lp_.Q(p, qH);
    rho[p] = lp_.Q(p, qRho);
    uu[p] = lay_.iu >= 0 ? u[p * nv + lay_.iu] : 0;
    P[p] = lp_.Q(p, qP);
  }
  SwarmField<PetscReal> aux, rate;
  SwarmField<PetscInt64> gid;
  SwarmField<PetscInt> flag;
  PetscCall(aux.Get(store_.swarm, fields::kAux));
  PetscCall(rate.Get(store_.swarm, fields::kRate));
  PetscCall(gid.Get(store_.swarm, fields::kGid));
  PetscCall(flag.Get(store_.swarm, fields::kFlag));
  std::vector<io::FieldView> fields = {{"x", 3, x.data()}, {"v", 3, v.data()},   {"m", 1, m.data()},
                                       {"h", 1, h.data()}, {"rho", 1, rho.data()}, {"u", 1, uu.data()},
                                       {"P", 1, P.data()}};
  // MHD: B, div B, curl B, h|div B|/|B|, the artificial resistivity and psi (physical units).
  std::vector<PetscReal> B, divB, curlB, err, alphaB, psi;
  if (par_.mhd.on) {
    B.assign(lp_.B.begin(), lp_.B.begin() + 3 * n);
    divB.resize(n);
    curlB.resize(3 * n);
    err.resize(n);
    PetscCall(MhdDivCurlB(par_, nl_, lp_, divB.data(), curlB.data()));
    for (PetscInt p = 0; p < n; ++p) {
      const PetscReal Bm = std::sqrt(B[3 * p] * B[3 * p] + B[3 * p + 1] * B[3 * p + 1] + B[3 * p + 2] * B[3 * p + 2]);
      err[p] = Bm > 0 ? h[p] * std::fabs(divB[p]) / Bm : 0;
    }
    fields.push_back({"B", 3, B.data()});
    fields.push_back({"divB", 1, divB.data()});
    fields.push_back({"curlB", 3, curlB.data()});
    fields.push_back({"divB_err", 1, err.data()});
    if (par_.mhd.ar == ArSwitch::TP13) {
      alphaB.resize(n);
      for (PetscInt p = 0; p < n; ++p) alphaB[p] = lp_.Q(p, qAlphaB);
      fields.push_back({"alphaB", 1, alphaB.data()});
    }
    if (lay_.ipsi >= 0) {
      psi.assign(lp_.psi.begin(), lp_.psi.begin() + n);
      fields.push_back({"psi", 1, psi.data()});
    }
  }
  // Potentials at the particle positions: A = (B_ext x x)/2 + A', phi; alpha = G_alpha.x + alpha', beta likewise.
  std::vector<PetscReal> A, phi, ealpha, ebeta;
  const PotentialBackground &bg = par_.mhd.bg;
  if (lay_.iA >= 0) {
    A.resize(3 * n);
    for (PetscInt p = 0; p < n; ++p) MhdFullVectorPotential(bg, &x[3 * p], u + p * nv + lay_.iA, &A[3 * p]);
    fields.push_back({"A", 3, A.data()});
  }
  if (lay_.iphi >= 0) {
    phi.resize(n);
    for (PetscInt p = 0; p < n; ++p) phi[p] = u[p * nv + lay_.iphi];
    fields.push_back({"phi", 1, phi.data()});
  }
  if (lay_.iealpha >= 0) {
    ealpha.resize(n);
    ebeta.resize(n);
    for (PetscInt p = 0; p < n; ++p) {
      ealpha[p] = MhdFullEulerPotential(bg.Galpha, &x[3 * p], u[p * nv + lay_.iealpha]);
      ebeta[p] = MhdFullEulerPotential(bg.Gbeta, &x[3 * p], u[p * nv + lay_.iebeta]);
    }
    fields.push_back({"alpha_euler", 1, ealpha.data()});
    fields.push_back({"beta_euler", 1, ebeta.data()});
  }
  std::vector<io::FieldView> all = fields;
  all.push_back({"state", (int)nv, u, "restart"});
  all.push_back({"aux", (int)kNaux, aux.data(), "restart"});
  all.push_back({"rate", (int)nv, rate.data(), "restart"});
  std::vector<PetscReal> flagr(n);
  for (PetscInt p = 0; p < n; ++p) flagr[p] = flag[p];
  all.push_back({"flag", 1, flagr.data(), "restart"});
  io::SnapshotMeta meta;
  meta.time = time_;
  meta.step = step_;
  meta.dim = par_.dim;
  meta.gamma = par_.gamma;
  meta.setup = setup_;
  meta.options = options_string_;
  meta.extra_real["dt_next"] = dt_next_;
  meta.extra_real["next_output"] = next_output_;
  meta.extra_int["output_index"] = output_index_;
  meta.extra_int["nvar"] = nv;
  for (int d = 0; d < 3; ++d) {
    const std::string ax(1, "xyz"[d]);
    meta.extra_real["domain_lo_" + ax] = dom_.lo[d];
    meta.extra_real["domain_hi_" + ax] = dom_.hi[d];
    meta.extra_int["periodic_" + ax] = dom_.periodic[d];
    meta.extra_real["grid_lo_" + ax] = grid_lo_[d];
    meta.extra_real["grid_hi_" + ax] = grid_hi_[d];
    meta.extra_real["bg_Bext_" + ax] = bg.Bext[d];
    meta.extra_real["bg_Galpha_" + ax] = bg.Galpha[d];
    meta.extra_real["bg_Gbeta_" + ax] = bg.Gbeta[d];
  }
  meta.extra_real["cell_min"] = cell_min_;
  PetscCall(io::WriteSnapshot(comm_, path, meta, n, gid.data(), all));
  const std::string base = path.substr(path.find_last_of('/') + 1);
  const std::string xmf = path.substr(0, path.size() - 3) + ".xmf";
  PetscCall(io::WriteXdmf(comm_, xmf, base, store_.GlobalCount(), time_, fields));
  PetscCall(flag.Restore());
  PetscCall(gid.Restore());
  PetscCall(rate.Restore());
  PetscCall(aux.Restore());
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCall(DestroyStateVec(&U));
  PetscCall(PetscLogEventEnd(ev.output, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::ReadRestart() {
  PetscFunctionBegin;
  io::SnapshotData sd;
  PetscCall(io::ReadSnapshot(comm_, ctl_.restart_file, &sd));
  auto need = [&](const char *key, int ncomp) -> const std::vector<PetscReal> * {
    auto it = sd.fields.find(key);
    if (it == sd.fields.end() || sd.ncomp[key] != ncomp) return nullptr;
    return &it->second;
  };
  const auto *state = need("restart/state", (int)lay_.nvar), *aux = need("restart/aux", (int)kNaux);
  const auto *rate = need("restart/rate", (int)lay_.nvar), *m = need("m", 1), *flag = need("restart/flag", 1);
  PetscCheck(state && aux && rate && m && flag, comm_, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: not a restart snapshot of this configuration (needs /restart/state with %" PetscInt_FMT " components; same -eos_type and -av_switch as the run that wrote it)",
             ctl_.restart_file.c_str(), lay_.nvar);
  PetscCheck(sd.meta.dim == par_.dim, comm_, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: written with -dim %" PetscInt_FMT ", run has -dim %" PetscInt_FMT,
             ctl_.restart_file.c_str(), sd.meta.dim, par_.dim);
  auto R = [&](const std::string &k) {
    auto it = sd.meta.extra_real.find(k);
    return it == sd.meta.extra_real.end() ? 0.0 : it->second;
  };
  auto I = [&](const std::string &k) {
    auto it = sd.meta.extra_int.find(k);
    return it == sd.meta.extra_int.end() ? (PetscInt64)0 : it->second;
  };
  dom_.dim = par_.dim;
  for (int d = 0; d < 3; ++d) {
    const std::string ax(1, "xyz"[d]);
    dom_.lo[d] = R("domain_lo_" + ax);
    dom_.hi[d] = R("domain_hi_" + ax);
    dom_.periodic[d] = I("periodic_" + ax) ? PETSC_TRUE : PETSC_FALSE;
    grid_lo_[d] = R("grid_lo_" + ax);
    grid_hi_[d] = R("grid_hi_" + ax);
    par_.mhd.bg.Bext[d] = R("bg_Bext_" + ax);
    par_.mhd.bg.Galpha[d] = R("bg_Galpha_" + ax);
    par_.mhd.bg.Gbeta[d] = R("bg_Gbeta_" + ax);
  }
  cell_min_ = R("cell_min");
  PetscCheck(cell_min_ > 0, comm_, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: lacks the domain attributes of a spmhd snapshot", ctl_.restart_file.c_str());
  setup_ = sd.meta.setup;
  PetscCall(store_.Create(comm_, dom_, grid_lo_, grid_hi_, cell_min_, lay_.nvar, Prefix()));
  std::vector<PetscInt> fl(sd.nlocal);
  for (PetscInt p = 0; p < sd.nlocal; ++p) fl[p] = (PetscInt)(*flag)[p];
  PetscCall(store_.Add(sd.nlocal, state->data(), sd.ids.data(), m->data(), fl.data(), aux->data()));
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  SwarmField<PetscReal> rt;
  PetscCall(rt.Get(store_.swarm, fields::kRate));
  std::copy(rate->begin(), rate->end(), rt.data() + (n - sd.nlocal) * lay_.nvar);
  PetscCall(rt.Restore());
  PetscCall(Migrate());
  time_ = sd.meta.time;
  step_ = sd.meta.step;
  dt_next_ = R("dt_next");
  next_output_ = R("next_output");
  output_index_ = (PetscInt)I("output_index");
  restarted_ = PETSC_TRUE;
  started_ = PETSC_TRUE;
  PetscFunctionReturn(0);
}

PetscErrorCode Sim::Run() {
  PetscFunctionBegin;
  PetscCall(MakeDir(comm_, ctl_.output_dir));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  if (!restarted_) {
    PetscCall(Start());
    if (!rank) {
      FILE *fp = std::fopen((ctl_.output_dir + "/diagnostics.csv").c_str(), "w");
      PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-output_dir: cannot write %s/diagnostics.csv", ctl_.output_dir.c_str());
      std::fprintf(fp, "step,time,dt,ekin,eint,emag,etot,px,py,pz,divB_mean,divB_max,eclean\n");
      std::fclose(fp);
    }
    PetscCall(AppendDiagnostics(0));
    PetscCall(WriteOutput(output_index_++));
    next_output_ = ctl_.output_dt > 0 ? time_ + ctl_.output_dt : ctl_.t_final;
  }
  PetscCheck(dt_next_ > 0 && std::isfinite(dt_next_), comm_, PETSC_ERR_FP, "time step is not positive (dt = %g)", (double)dt_next_);
  PetscLogDouble wall0;
  PetscCall(PetscTime(&wall0));
  const PetscInt step0 = step_;
  PetscReal dt_max = 0;  // largest step taken (for the resistivity line of the summary)
  const PetscReal eps = 1e-12 * std::max((PetscReal)1, ctl_.t_final);
  PetscCall(PetscLogStagePush(ev.stage_step));
  PetscCall(BuildHalo());
  const PetscReal dt_start = dt_next_;
  while (time_ < ctl_.t_final - eps && step_ - step0 < ctl_.max_steps) {
    // A run that went unstable shows it in its time step: stop with the last good snapshot kept.
    PetscCheck(std::isfinite(dt_next_) && dt_next_ > 1e-8 * dt_start, comm_, PETSC_ERR_FP,
               "time step collapsed to %g at t = %g, step %" PetscInt_FMT " (started at %g): the run went unstable; the last good snapshot is in %s",
               (double)dt_next_, (double)time_, step_, (double)dt_start, ctl_.output_dir.c_str());
    PetscReal dt = std::min(dt_next_, ctl_.t_final - time_);
    if (next_output_ > time_ && next_output_ - time_ < dt) dt = next_output_ - time_;
    PetscCall(Advance(dt));
    dt = dt_last_;
    dt_max = std::max(dt_max, dt);
    if (step_ % ctl_.diag_every == 0) PetscCall(AppendDiagnostics(dt));
    const bool done = time_ >= ctl_.t_final - eps;
    if (time_ >= next_output_ - eps || done) {
      PetscCall(PetscLogStagePop());
      PetscCall(WriteOutput(output_index_++));
      PetscCall(PetscLogStagePush(ev.stage_step));
      while (next_output_ <= time_ + eps && ctl_.output_dt > 0) next_output_ += ctl_.output_dt;
      if (ctl_.output_dt == 0) next_output_ = ctl_.t_final;
    }
    PetscCall(Progress(wall0, dt, done ? PETSC_TRUE : PETSC_FALSE));
  }
  PetscCall(PetscLogStagePop());
  if (step_ - step0 >= ctl_.max_steps && time_ < ctl_.t_final - eps) {
    // Stopped by -max_steps: keep the state so that -restart continues from here.
    PetscCall(WriteOutput(output_index_++));
    PetscCall(PetscPrintf(comm_, "stopped after -max_steps %" PetscInt_FMT " at t = %g\n", ctl_.max_steps, (double)time_));
  }
  PetscLogDouble wall1;
  PetscCall(PetscTime(&wall1));
  if (ark_) PetscCall(ark_->PrintStats(comm_));
  PetscInt ts_lin = 0;
  if (!ark_) PetscCall(TSGetKSPIterations(ts_, &ts_lin));
  PetscCall(PetscPrintf(comm_, "run summary: %" PetscInt_FMT " steps, %" PetscInt64_FMT " RHS evaluations, %" PetscInt64_FMT
                        " implicit resistive solves, %" PetscInt64_FMT " linear iterations, %.3f s\n",
                        step_ - step0, nrhs_, resist_.Solves(), resist_.Iterations() + ts_lin, (double)(wall1 - wall0)));
  if (rs_.on && step_ > step0) {
    PetscReal dte = dt_eta_min_;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &dte, 1, MPIU_REAL, MPI_MIN, comm_));
    PetscCall(PetscPrintf(comm_, "resistivity: explicit diffusive limit %.6e, largest step %.6e (%.2f times the limit)\n", (double)dte,
                          (double)dt_max, (double)(dt_max / dte)));
  }
  PetscCall(ExactError());
  if (ctl_.fit_growth_from >= 0) PetscCall(ReportGrowthRate());
  PetscFunctionReturn(0);
}

}  // namespace spmhd
