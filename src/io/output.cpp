#include "io/output.hpp"

#include <petsctime.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/events.hpp"
#include "io/diagnostics.hpp"
#include "io/snapshot.hpp"
#include "mhd/mhd.hpp"
#include "mhd/potentials.hpp"

namespace spmhd {

namespace {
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

PetscErrorCode Output::MakeOutputDir() {
  PetscFunctionBegin;
  PetscCall(MakeDir(m_.comm, m_.ctl.output_dir));
  PetscFunctionReturn(0);
}

PetscErrorCode Output::StartDiagnostics() {
  PetscFunctionBegin;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(m_.comm, &rank));
  if (!rank) {
    FILE *fp = std::fopen((m_.ctl.output_dir + "/diagnostics.csv").c_str(), "w");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-output_dir: cannot write %s/diagnostics.csv", m_.ctl.output_dir.c_str());
    std::fprintf(fp, "step,time,dt,ekin,eint,emag,etot,px,py,pz,divB_mean,divB_max,eclean\n");
    std::fclose(fp);
  }
  PetscFunctionReturn(0);
}


// Relative L1 and L2 errors of B against the setup's exact field at the current time.
PetscErrorCode Output::ExactError() {
  PetscFunctionBegin;
  if (!exact_B_ || !par_.mhd.on) PetscFunctionReturn(0);
  Vec U;
  PetscCall(m_.CreateStateVec(&U));
  PetscCall(rhs_.Density(U));
  PetscCall(m_.DestroyStateVec(&U));
  const LocalParticles &lp = rhs_.Local();
  PetscReal loc[4] = {0, 0, 0, 0};  // sum |dB|, sum |Be|, sum |dB|^2, sum |Be|^2 (weights m/rho)
  for (PetscInt p = 0; p < lp.nown; ++p) {
    if (lp.Q(p, qFlag) != 0) continue;
    PetscReal Be[3];
    exact_B_(lp.X(p), st_.Time(), Be);
    const PetscReal w = lp.Q(p, qM) / lp.Q(p, qRho), *B = lp.Bv(p);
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
  PetscCallMPI(MPI_Allreduce(loc, g, 4, MPIU_REAL, MPI_SUM, m_.comm));
  PetscCall(PetscPrintf(m_.comm, "B error against the exact solution at t = %.10g: relative L1 %.6e, relative L2 %.6e\n", (double)st_.Time(),
                        (double)(g[1] > 0 ? g[0] / g[1] : 0), (double)(g[3] > 0 ? std::sqrt(g[2] / g[3]) : 0)));
  PetscFunctionReturn(0);
}

PetscErrorCode Output::AppendDiagnostics(PetscReal dt) {
  PetscFunctionBegin;
  Vec U;
  Diagnostics dg;
  PetscCall(m_.CreateStateVec(&U));
  PetscCall(ComputeDiagnostics(m_, rhs_, U, &dg));
  PetscCall(m_.DestroyStateVec(&U));
  if (m_.ctl.fit_growth_from >= 0) emag_history_.emplace_back(st_.Time(), dg.emag);
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(m_.comm, &rank));
  if (!rank) {
    const std::string path = m_.ctl.output_dir + "/diagnostics.csv";
    FILE *fp = std::fopen(path.c_str(), "a");
    PetscCheck(fp, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot append to %s", path.c_str());
    std::fprintf(fp, "%" PetscInt_FMT ",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", st_.Step(),
                 (double)st_.Time(), (double)dt, (double)dg.ekin, (double)dg.eint, (double)dg.emag, (double)dg.etot, (double)dg.p[0],
                 (double)dg.p[1], (double)dg.p[2], (double)dg.divB_mean, (double)dg.divB_max, (double)dg.eclean);
    std::fclose(fp);
  }
  PetscFunctionReturn(0);
}

// -fit_growth_from T: least-squares line ln E_mag = a + s t through the diagnostics rows with t >= T
// (the growth rate of E_mag, twice that of |B|), printed on one line.
PetscErrorCode Output::ReportGrowthRate() {
  PetscFunctionBegin;
  PetscReal n = 0, st = 0, sy = 0, stt = 0, sty = 0, t1 = 0;
  for (const auto &te : emag_history_) {
    if (te.first < m_.ctl.fit_growth_from || !(te.second > 0)) continue;
    const PetscReal t = te.first, y = std::log(te.second);
    n += 1;
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
    t1 = t;
  }
  const PetscReal det = n * stt - st * st;
  PetscCheck(n >= 2 && det > 0, m_.comm, PETSC_ERR_ARG_OUTOFRANGE,
             "-fit_growth_from %g: fewer than two diagnostics rows with t >= %g and E_mag > 0 to fit", (double)m_.ctl.fit_growth_from,
             (double)m_.ctl.fit_growth_from);
  const PetscReal s = (n * sty - st * sy) / det;
  PetscCall(PetscPrintf(m_.comm, "growth rate of E_mag: s = %.6g (fit from t = %g to %g, %d points)\n", (double)s, (double)m_.ctl.fit_growth_from,
                        (double)t1, (int)n));
  PetscFunctionReturn(0);
}

PetscErrorCode Output::Progress(double wall_start, PetscReal dt, PetscBool force) {
  PetscFunctionBegin;
  if (m_.ctl.quiet) PetscFunctionReturn(0);
  if (!force && st_.Step() % m_.ctl.progress_every) PetscFunctionReturn(0);
  PetscLogDouble now;
  PetscCall(PetscTime(&now));
  const double elapsed = now - wall_start;
  const double frac = m_.ctl.t_final > 0 ? std::min(1.0, (double)(st_.Time() / m_.ctl.t_final)) : 1.0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0;
  PetscCall(PetscPrintf(m_.comm, "step %7" PetscInt_FMT "  t = %-12.6g  dt = %-11.4e  %5.1f%%  %7.2f steps/s  ETA %8.1f s\n", st_.Step(),
                        (double)st_.Time(), (double)dt, 100 * frac, elapsed > 0 ? st_.Step() / elapsed : 0.0, eta));
  PetscFunctionReturn(0);
}

PetscErrorCode Output::WriteNext() {
  PetscFunctionBegin;
  char name[64];
  std::snprintf(name, sizeof(name), "snap_%05d.h5", (int)output_index_++);
  PetscCall(WriteSnapshot(m_.ctl.output_dir + "/" + name));
  PetscCall(io::WriteXdmfSeries(m_.comm, m_.ctl.output_dir));
  PetscFunctionReturn(0);
}

// Snapshot of the current swarm state: output fields from a fresh density pass, plus the
// restart group (h guesses, switch state, leapfrog rate, dt) so a restart continues bit for bit.
PetscErrorCode Output::WriteSnapshot(const std::string &path) {
  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(ev.stage_io));
  PetscCall(PetscLogEventBegin(ev.output, 0, 0, 0, 0));
  Vec U;
  PetscCall(m_.CreateStateVec(&U));
  PetscCall(rhs_.Density(U));
  const LocalParticles &lp = rhs_.Local();
  const PetscInt n = lp.nown, nv = lay_.nvar;
  const PetscScalar *u;
  PetscCall(VecGetArrayRead(U, &u));
  std::vector<PetscReal> x(3 * n), v(3 * n), m(n), h(n), rho(n), uu(n), P(n);
  for (PetscInt p = 0; p < n; ++p) {
    for (int d = 0; d < 3; ++d) {
      x[3 * p + d] = u[p * nv + lay_.ix + d];
      v[3 * p + d] = u[p * nv + lay_.iv + d];
    }
    m[p] = lp.Q(p, qM);
    h[p] = lp.Q(p, qH);
    rho[p] = lp.Q(p, qRho);
    uu[p] = lay_.iu >= 0 ? u[p * nv + lay_.iu] : 0;
    P[p] = lp.Q(p, qP);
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
    B.assign(lp.B.begin(), lp.B.begin() + 3 * n);
    divB.resize(n);
    curlB.resize(3 * n);
    err.resize(n);
    PetscCall(MhdDivCurlB(par_, rhs_.List(), lp, divB.data(), curlB.data()));
    for (PetscInt p = 0; p < n; ++p) {
      const PetscReal Bm = std::sqrt(B[3 * p] * B[3 * p] + B[3 * p + 1] * B[3 * p + 1] + B[3 * p + 2] * B[3 * p + 2]);
      err[p] = Bm > 0 ? h[p] * std::fabs(divB[p]) / Bm : 0;
    }
    fields.push_back({"B", 3, B.data()});
    fields.push_back({"divB", 1, divB.data()});
    fields.push_back({"curlB", 3, curlB.data()});
    fields.push_back({"divB_err", 1, err.data()});
    if (par_.mhd.ar == ArSwitch::TP13 && par_.mhd.formulation == Formulation::B) {
      alphaB.resize(n);
      for (PetscInt p = 0; p < n; ++p) alphaB[p] = lp.Q(p, qAlphaB);
      fields.push_back({"alphaB", 1, alphaB.data()});
    }
    if (lay_.ipsi >= 0) {
      psi.assign(lp.psi.begin(), lp.psi.begin() + n);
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
  meta.time = st_.Time();
  meta.step = st_.Step();
  meta.dim = par_.dim;
  meta.gamma = par_.gamma;
  meta.setup = m_.setup;
  meta.options = m_.options_string;
  meta.extra_real["dt_next"] = st_.TimeStep();
  meta.extra_real["next_output"] = next_output_;
  meta.extra_int["output_index"] = output_index_;
  meta.extra_int["nvar"] = nv;
  for (int d = 0; d < 3; ++d) {
    const std::string ax(1, "xyz"[d]);
    meta.extra_real["domain_lo_" + ax] = m_.dom.lo[d];
    meta.extra_real["domain_hi_" + ax] = m_.dom.hi[d];
    meta.extra_int["periodic_" + ax] = m_.dom.periodic[d];
    meta.extra_real["m_.grid_lo" + ax] = m_.grid_lo[d];
    meta.extra_real["m_.grid_hi" + ax] = m_.grid_hi[d];
    meta.extra_real["bg_Bext_" + ax] = bg.Bext[d];
    meta.extra_real["bg_Galpha_" + ax] = bg.Galpha[d];
    meta.extra_real["bg_Gbeta_" + ax] = bg.Gbeta[d];
  }
  meta.extra_real["cell_min"] = m_.cell_min;
  PetscCall(io::WriteSnapshot(m_.comm, path, meta, n, gid.data(), all));
  const std::string base = path.substr(path.find_last_of('/') + 1);
  const std::string xmf = path.substr(0, path.size() - 3) + ".xmf";
  PetscCall(io::WriteXdmf(m_.comm, xmf, base, store_.GlobalCount(), st_.Time(), fields));
  PetscCall(flag.Restore());
  PetscCall(gid.Restore());
  PetscCall(rate.Restore());
  PetscCall(aux.Restore());
  PetscCall(VecRestoreArrayRead(U, &u));
  PetscCall(m_.DestroyStateVec(&U));
  PetscCall(PetscLogEventEnd(ev.output, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

PetscErrorCode Output::ReadRestart(const std::string &file) {
  PetscFunctionBegin;
  io::SnapshotData sd;
  PetscCall(io::ReadSnapshot(m_.comm, file, &sd));
  auto need = [&](const char *key, int ncomp) -> const std::vector<PetscReal> * {
    auto it = sd.fields.find(key);
    if (it == sd.fields.end() || sd.ncomp[key] != ncomp) return nullptr;
    return &it->second;
  };
  const auto *state = need("restart/state", (int)lay_.nvar), *aux = need("restart/aux", (int)kNaux);
  const auto *rate = need("restart/rate", (int)lay_.nvar), *m = need("m", 1), *flag = need("restart/flag", 1);
  PetscCheck(state && aux && rate && m && flag, m_.comm, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: not a restart snapshot of this configuration (needs /restart/state with %" PetscInt_FMT " components; same -eos_type and -av_switch as the run that wrote it)",
             file.c_str(), lay_.nvar);
  PetscCheck(sd.meta.dim == par_.dim, m_.comm, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: written with -dim %" PetscInt_FMT ", run has -dim %" PetscInt_FMT,
             file.c_str(), sd.meta.dim, par_.dim);
  auto R = [&](const std::string &k) {
    auto it = sd.meta.extra_real.find(k);
    return it == sd.meta.extra_real.end() ? 0.0 : it->second;
  };
  auto I = [&](const std::string &k) {
    auto it = sd.meta.extra_int.find(k);
    return it == sd.meta.extra_int.end() ? (PetscInt64)0 : it->second;
  };
  m_.dom.dim = par_.dim;
  for (int d = 0; d < 3; ++d) {
    const std::string ax(1, "xyz"[d]);
    m_.dom.lo[d] = R("domain_lo_" + ax);
    m_.dom.hi[d] = R("domain_hi_" + ax);
    m_.dom.periodic[d] = I("periodic_" + ax) ? PETSC_TRUE : PETSC_FALSE;
    m_.grid_lo[d] = R("m_.grid_lo" + ax);
    m_.grid_hi[d] = R("m_.grid_hi" + ax);
    m_.par.mhd.bg.Bext[d] = R("bg_Bext_" + ax);
    m_.par.mhd.bg.Galpha[d] = R("bg_Galpha_" + ax);
    m_.par.mhd.bg.Gbeta[d] = R("bg_Gbeta_" + ax);
  }
  m_.cell_min = R("cell_min");
  PetscCheck(m_.cell_min > 0, m_.comm, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: lacks the domain attributes of a spmhd snapshot", file.c_str());
  m_.setup = sd.meta.setup;
  PetscCall(store_.Create(m_.comm, m_.dom, m_.grid_lo, m_.grid_hi, m_.cell_min, lay_.nvar, m_.Prefix()));
  std::vector<PetscInt> fl(sd.nlocal);
  for (PetscInt p = 0; p < sd.nlocal; ++p) fl[p] = (PetscInt)(*flag)[p];
  PetscCall(store_.Add(sd.nlocal, state->data(), sd.ids.data(), m->data(), fl.data(), aux->data()));
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  SwarmField<PetscReal> rt;
  PetscCall(rt.Get(store_.swarm, fields::kRate));
  std::copy(rate->begin(), rate->end(), rt.data() + (n - sd.nlocal) * lay_.nvar);
  PetscCall(rt.Restore());
  PetscCall(st_.Migrate());
  st_.Resume(sd.meta.time, sd.meta.step, R("dt_next"));
  next_output_ = R("next_output");
  output_index_ = (PetscInt)I("output_index");
  PetscFunctionReturn(0);
}

}  // namespace spmhd
