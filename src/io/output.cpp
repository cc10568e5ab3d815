#include "io/output.hpp"

#include <petsctime.h>
#include <dirent.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>

#include "core/tight.hpp"
#include "core/events.hpp"
#include "core/guards.hpp"
#include "io/diagnostics.hpp"
#include "io/snapshot.hpp"
#include "mhd/mhd.hpp"
#include "mhd/potentials.hpp"
#include "particles/check.hpp"

namespace spmhd {

namespace {
const char kDiagHeader[] = "step,time,dt,ekin,eint,emag,etot,px,py,pz,divB_mean,divB_max,eclean\n";

// -restart DIR: the complete snap_*.h5 in DIR (opens, has /restart/state and the step and time
// attributes) with the largest (step, time); rank 0 looks, every rank gets the name.
PetscErrorCode NewestSnapshot(MPI_Comm comm, const std::string &dir, std::string *file) {
  PetscFunctionBegin;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  char best[PETSC_MAX_PATH_LEN] = "";
  if (!rank) {
    H5E_auto2_t efunc;
    void *edata;
    H5Eget_auto2(H5E_DEFAULT, &efunc, &edata);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // a truncated file is skipped, not reported
    long long best_step = -1;
    double best_time = -1;
    if (DIR *d = opendir(dir.c_str())) {
      while (struct dirent *e = readdir(d)) {
        const std::string name = e->d_name;
        if (name.size() < 9 || name.compare(0, 5, "snap_") || name.compare(name.size() - 3, 3, ".h5")) continue;
        const std::string path = dir + "/" + name;
        const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0) continue;
        long long step = -1;
        double t = -1;
        bool ok = H5Lexists(f, "restart", H5P_DEFAULT) > 0 && H5Lexists(f, "restart/state", H5P_DEFAULT) > 0;
        for (const char *an : {"step", "time"}) {
          const hid_t a = ok ? H5Aopen(f, an, H5P_DEFAULT) : -1;
          ok = a >= 0 && (an[0] == 's' ? H5Aread(a, H5T_NATIVE_LLONG, &step) : H5Aread(a, H5T_NATIVE_DOUBLE, &t)) >= 0;
          if (a >= 0) H5Aclose(a);
        }
        H5Fclose(f);
        if (ok && (step > best_step || (step == best_step && t > best_time))) {
          best_step = step;
          best_time = t;
          std::snprintf(best, sizeof(best), "%s", path.c_str());
        }
      }
      closedir(d);
    }
    H5Eset_auto2(H5E_DEFAULT, efunc, edata);
  }
  PetscCallMPI(MPI_Bcast(best, sizeof(best), MPI_CHAR, 0, comm));
  PetscCheck(best[0], comm, PETSC_ERR_FILE_OPEN, "-restart %s: the directory holds no complete snapshot (snap_*.h5 with /restart/state)", dir.c_str());
  *file = best;
  PetscFunctionReturn(0);
}

// The swarm fields of the /restart group besides the state, with the global ids.
struct RestartAccess {
  SwarmField<PetscReal> aux, rate;
  SwarmField<PetscInt64> gid;
  SwarmField<PetscInt> flag;
  PetscErrorCode Get(DM swarm) {
    PetscFunctionBegin;
    PetscCall(aux.Get(swarm, fields::kAux));
    PetscCall(rate.Get(swarm, fields::kRate));
    PetscCall(gid.Get(swarm, fields::kGid));
    PetscCall(flag.Get(swarm, fields::kFlag));
    PetscFunctionReturn(0);
  }
  PetscErrorCode Restore() {
    PetscFunctionBegin;
    PetscCall(flag.Restore());
    PetscCall(gid.Restore());
    PetscCall(rate.Restore());
    PetscCall(aux.Restore());
    PetscFunctionReturn(0);
  }
};

// Snapshot field `name`: components first .. first+ncomp-1 of a particle-major array with `stride`
// values per particle (a is NULL where the rank has no particles).
io::FieldView StridedView(const char *name, int ncomp, const PetscReal *a, PetscInt first, PetscInt stride) {
  return {name, ncomp, a ? a + first : nullptr, "particles", (int)stride};
}

// Snapshot field u: the state's slot, or n zeros (held in *zero) without an energy equation.
io::FieldView InternalEnergy(const StateLayout &lay, PetscInt n, const PetscReal *state, std::vector<PetscReal> *zero) {
  if (lay.iu >= 0) return StridedView("u", 1, state, lay.iu, lay.nvar);
  zero->assign(n, 0);
  return {"u", 1, zero->data()};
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
    std::fputs(kDiagHeader, fp);
    std::fclose(fp);
  }
  PetscFunctionReturn(0);
}


// Relative L1 and L2 errors of B against the setup's exact field at the current time.
PetscErrorCode Output::ExactError() {
  PetscFunctionBegin;
  if (!exact_B_ || !par_.mhd.on) PetscFunctionReturn(0);
  SwarmFieldVec U;
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscCall(rhs_.Density(U));
  PetscCall(U.Destroy());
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
  SwarmFieldVec U;
  Diagnostics dg;
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscCall(ComputeDiagnostics(m_, rhs_, U, &dg));
  PetscCall(U.Destroy());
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

std::string Output::SnapName(PetscInt index) const {
  char name[64];
  std::snprintf(name, sizeof(name), "snap_%05d.h5", (int)index);
  return m_.ctl.output_dir + "/" + name;
}

// The snapshot records the output index and the next output time that follow it, so that a
// restart from it goes on with the very names and times of the uninterrupted run.
PetscErrorCode Output::WriteNext() {
  PetscFunctionBegin;
  last_written_ = SnapName(output_index_++);
  PetscCall(WriteSnapshot(last_written_, true, true));
  PetscFunctionReturn(0);
}

// A snapshot between output times (-max_steps, a signal, -max_walltime): under the name the next
// regular snapshot will have, which the continued run then overwrites, so that an interrupted and
// restarted run leaves the snapshots of the uninterrupted one.
PetscErrorCode Output::WriteStop() {
  PetscFunctionBegin;
  last_written_ = SnapName(output_index_);
  PetscCall(WriteSnapshot(last_written_, true));
  PetscFunctionReturn(0);
}

// The /restart group: the state, the switch state, the last rate and the boundary flags.
void Output::RestartFields(PetscInt n, const PetscReal *state, const PetscReal *aux, const PetscReal *rate, const PetscInt *flag,
                           std::vector<PetscReal> *flagr, std::vector<io::FieldView> *all) const {
  const PetscInt nv = lay_.nvar;
  all->push_back({"state", (int)nv, state, "restart"});
  all->push_back({"aux", (int)lay_.naux, aux, "restart"});
  all->push_back({"rate", (int)nv, rate, "restart"});
  flagr->resize(n);
  for (PetscInt p = 0; p < n; ++p) (*flagr)[p] = flag[p];
  all->push_back({"flag", 1, flagr->data(), "restart"});
}

// Root attributes: time, step, setup, options, and what a restart needs to go on where this run goes on.
io::SnapshotMeta Output::Meta() const {
  const PotentialBackground &bg = par_.mhd.bg;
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
  meta.extra_int["nvar"] = lay_.nvar;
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
  return meta;
}

// Snapshot of the current swarm state: output fields from a density pass (the step's last one
// where it saw these positions, Rhs::PrepareLocal), plus the
// restart group (h guesses, switch state, leapfrog rate, dt) so a restart continues bit for bit.
PetscErrorCode Output::WriteSnapshot(const std::string &path, bool series, bool background) {
  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(ev.stage_io));
  PetscCall(PetscLogEventBegin(ev.output, 0, 0, 0, 0));
  PetscCall(commit_.Wait(m_.comm));  // the last snapshot's files first
  SwarmFieldVec U;
  PetscCall(U.Create(store_.swarm, fields::kState));
  PetscCall(rhs_.Density(U));
  const LocalParticles &lp = rhs_.Local();
  const PetscInt n = lp.nown, nv = lay_.nvar;
  VecArrayRead ua;
  PetscCall(ua.Get(U));
  const PetscScalar *u = ua.data();
  // The positions in the periodic box, as the migration after the snapshot leaves them (a restart
  // from it takes the same state as the run going on).
  std::vector<PetscReal> wrapped;
  for (PetscInt p = 0; p < n; ++p) {
    PetscReal x[3] = {u[p * nv + lay_.ix], u[p * nv + lay_.ix + 1], u[p * nv + lay_.ix + 2]};
    if (!store_.WrapPosition(x)) continue;
    if (wrapped.empty()) wrapped.assign(u, u + n * nv);
    std::copy_n(x, 3, &wrapped[p * nv + lay_.ix]);
  }
  if (!wrapped.empty()) u = wrapped.data();
  const PetscReal *q = lp.q.data();
  RestartAccess ra;
  PetscCall(ra.Get(store_.swarm));
  // Views of the state (nv values per particle) and of the density-pass quantities (kNq per
  // particle) where a field is stored; arrays only for the fields computed here.
  std::vector<PetscReal> zero;
  std::vector<io::FieldView> fields = {StridedView("x", 3, u, lay_.ix, nv),   StridedView("v", 3, u, lay_.iv, nv),
                                       StridedView("m", 1, q, qM, kNq),       StridedView("h", 1, q, qH, kNq),
                                       StridedView("rho", 1, q, qRho, kNq),   InternalEnergy(lay_, n, u, &zero),
                                       StridedView("P", 1, q, qP, kNq)};
  // MHD: B, div B, curl B, h|div B|/|B|, the artificial resistivity and psi (physical units).
  std::vector<PetscReal> divB, curlB, err;
  if (par_.mhd.on) {
    ResizeDiscard(divB, n);
    ResizeDiscard(curlB, 3 * n);
    ResizeDiscard(err, n);
    PetscCall(MhdDivCurlB(par_, rhs_.List(), lp, divB.data(), curlB.data()));
    for (PetscInt p = 0; p < n; ++p) {
      const PetscReal *B = lp.Bv(p);
      const PetscReal Bm = std::sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]);
      err[p] = Bm > 0 ? lp.Q(p, qH) * std::fabs(divB[p]) / Bm : 0;
    }
    fields.push_back(StridedView("B", 3, lp.BBase(), 0, lp.BStride()));
    fields.push_back({"divB", 1, divB.data()});
    fields.push_back({"curlB", 3, curlB.data()});
    fields.push_back({"divB_err", 1, err.data()});
    if (par_.mhd.ar == ArSwitch::TP13 && par_.mhd.formulation == Formulation::B)
      fields.push_back(StridedView("alphaB", 1, q, qAlphaB, kNq));
    if (lay_.ipsi >= 0) fields.push_back({"psi", 1, lp.psi.data()});
  }
  // Potentials at the particle positions: A = (B_ext x x)/2 + A', phi; alpha = G_alpha.x + alpha', beta likewise.
  std::vector<PetscReal> A, ealpha, ebeta;
  const PotentialBackground &bg = par_.mhd.bg;
  if (lay_.iA >= 0) {
    A.resize(3 * n);
    for (PetscInt p = 0; p < n; ++p) MhdFullVectorPotential(bg, u + p * nv + lay_.ix, u + p * nv + lay_.iA, &A[3 * p]);
    fields.push_back({"A", 3, A.data()});
  }
  if (lay_.iphi >= 0) fields.push_back(StridedView("phi", 1, u, lay_.iphi, nv));
  if (lay_.iealpha >= 0) {
    ealpha.resize(n);
    ebeta.resize(n);
    for (PetscInt p = 0; p < n; ++p) {
      ealpha[p] = MhdFullEulerPotential(bg.Galpha, u + p * nv + lay_.ix, u[p * nv + lay_.iealpha]);
      ebeta[p] = MhdFullEulerPotential(bg.Gbeta, u + p * nv + lay_.ix, u[p * nv + lay_.iebeta]);
    }
    fields.push_back({"alpha_euler", 1, ealpha.data()});
    fields.push_back({"beta_euler", 1, ebeta.data()});
  }
  std::vector<io::FieldView> all = fields;
  std::vector<PetscReal> flagr;
  RestartFields(n, u, ra.aux.data(), ra.rate.data(), ra.flag.data(), &flagr, &all);
  const io::SnapshotMeta meta = Meta();
  std::string tmp;
  PetscCall(io::WriteSnapshot(m_.comm, path, meta, n, ra.gid.data(), all, &tmp));
  // Rank 0 completes the files: the snapshot to disk under its name, then its XDMF and the series
  // (which lists the snapshots present), so that no XDMF names a snapshot not yet complete.
  const std::string base = path.substr(path.find_last_of('/') + 1);
  const std::string xmf = path.substr(0, path.size() - 3) + ".xmf";
  const std::string xtext = io::XdmfText(base, store_.GlobalCount(), st_.Time(), fields), dir = m_.ctl.output_dir;
  io::BackgroundCommit::Job job = [tmp, path, xmf, xtext, dir, series](std::string *what) {
    int err = io::CommitLocal(tmp, path);
    if (err) *what = "Cannot complete snapshot " + path + " (from " + tmp + ")";
    if (!err && (err = io::WriteReplacing(xmf, xtext))) *what = "Cannot write XDMF file " + xmf;
    if (!err && series && (err = io::XdmfSeriesLocal(dir))) *what = "Cannot write XDMF series " + dir + "/snapshots.xmf";
    return err;
  };
  if (background) PetscCall(commit_.Start(m_.comm, std::move(job)));
  else PetscCall(commit_.Run(m_.comm, std::move(job)));
  PetscCall(ra.Restore());
  PetscCall(ua.Restore());
  PetscCall(U.Destroy());
  // A snapshot is a synchronisation point: the next pass builds its neighbour list afresh, as a
  // run restarted from this snapshot does (a list reused from here would sum in another order).
  rhs_.DropList();
  PetscCall(PetscLogEventEnd(ev.output, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

// The state after a step that failed the state guard, without a density pass (none may settle on
// such a state): x, v, m, h, u, rho of the step's last pass where it covers the particles, and
// the restart group. crash_NNNNN.h5 (NNNNN: the step), so that no restart takes it for a snapshot.
PetscErrorCode Output::WriteCrash(std::string *path) {
  PetscFunctionBegin;
  char name[64];
  std::snprintf(name, sizeof(name), "crash_%05d.h5", (int)st_.Step());
  *path = m_.ctl.output_dir + "/" + name;
  PetscCall(commit_.Wait(m_.comm));
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  const PetscInt nv = lay_.nvar;
  SwarmField<PetscReal> state, mass;
  RestartAccess ra;
  PetscCall(state.Get(store_.swarm, fields::kState));
  PetscCall(mass.Get(store_.swarm, fields::kMass));
  PetscCall(ra.Get(store_.swarm));
  const PetscReal *aux = ra.aux.data();
  std::vector<PetscReal> zero;
  std::vector<io::FieldView> all = {StridedView("x", 3, state.data(), lay_.ix, nv), StridedView("v", 3, state.data(), lay_.iv, nv),
                                    {"m", 1, mass.data()}, StridedView("h", 1, aux, aH, lay_.naux),
                                    InternalEnergy(lay_, n, state.data(), &zero)};
  const LocalParticles &lp = rhs_.Local();
  PetscInt covered = lp.nown == n ? 1 : 0;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &covered, 1, MPIU_INT, MPI_MIN, m_.comm));
  if (covered) all.push_back(StridedView("rho", 1, lp.q.data(), qRho, kNq));
  std::vector<PetscReal> flagr;
  RestartFields(n, state.data(), aux, ra.rate.data(), ra.flag.data(), &flagr, &all);
  PetscCall(io::WriteSnapshot(m_.comm, *path, Meta(), n, ra.gid.data(), all));
  PetscCall(ra.Restore());
  PetscCall(mass.Restore());
  PetscCall(state.Restore());
  PetscFunctionReturn(0);
}

// A restarted run keeps the rows of diagnostics.csv up to its restart step and drops the rest (the
// interrupted run's rows after it), so that it leaves the rows of the uninterrupted run. Rows kept
// feed the -fit_growth_from history.
PetscErrorCode Output::ResumeDiagnostics() {
  PetscFunctionBegin;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(m_.comm, &rank));
  const std::string path = m_.ctl.output_dir + "/diagnostics.csv";
  std::vector<PetscReal> hist;  // (t, E_mag) of the rows kept
  int ok = 1;
  if (!rank) {
    std::vector<std::string> keep;
    if (FILE *fp = std::fopen(path.c_str(), "r")) {
      char line[4096];
      while (std::fgets(line, sizeof(line), fp)) {
        long long step;
        double t, dt, ekin, eint, emag;
        if (std::sscanf(line, "%lld,%lf,%lf,%lf,%lf,%lf", &step, &t, &dt, &ekin, &eint, &emag) == 6) {
          if (step > st_.Step()) continue;
          hist.push_back(t);
          hist.push_back(emag);
        } else if (!keep.empty()) continue;  // the header line only at the top
        keep.emplace_back(line);
      }
      std::fclose(fp);
    }
    if (keep.empty()) keep.emplace_back(kDiagHeader);
    FILE *fp = std::fopen(path.c_str(), "w");
    ok = fp ? 1 : 0;
    if (fp) {
      for (const std::string &l : keep) std::fputs(l.c_str(), fp);
      std::fclose(fp);
    }
  }
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, m_.comm));
  PetscCheck(ok, m_.comm, PETSC_ERR_FILE_OPEN, "-output_dir: cannot write %s", path.c_str());
  if (m_.ctl.fit_growth_from >= 0) {
    PetscInt nh = (PetscInt)hist.size();
    PetscCallMPI(MPI_Bcast(&nh, 1, MPIU_INT, 0, m_.comm));
    hist.resize(nh);
    PetscCallMPI(MPI_Bcast(hist.data(), (int)nh, MPIU_REAL, 0, m_.comm));
    for (PetscInt k = 0; k + 1 < nh; k += 2) emag_history_.emplace_back(hist[k], hist[k + 1]);
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Output::ReadRestart(const std::string &name) {
  PetscFunctionBegin;
  std::string file = name;
  {
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(m_.comm, &rank));
    struct stat sb;
    int isdir = !rank && stat(name.c_str(), &sb) == 0 && S_ISDIR(sb.st_mode) ? 1 : 0;
    PetscCallMPI(MPI_Bcast(&isdir, 1, MPI_INT, 0, m_.comm));
    if (isdir) PetscCall(NewestSnapshot(m_.comm, name, &file));
  }
  io::SnapshotData sd;
  PetscCall(io::ReadSnapshot(m_.comm, file, &sd));
  auto need = [&](const char *key, int ncomp) -> const std::vector<PetscReal> * {
    auto it = sd.fields.find(key);
    if (it == sd.fields.end() || sd.ncomp[key] != ncomp) return nullptr;
    return &it->second;
  };
  const int na = (int)lay_.naux;
  const auto *state = need("restart/state", (int)lay_.nvar), *aux = need("restart/aux", na);
  std::vector<PetscReal> aux_conv;
  PetscBool bins = PETSC_TRUE;  // the individual steps' slots are in the file (or not needed)
  for (const int old_n : {(int)aDlnhDtPrev, (int)kNauxCore, (int)kNaux, (int)kNauxPot}) {
    if (aux || old_n == na || !need("restart/aux", old_n)) continue;
    // Written before the h guess kept its previous d ln h/dt (6 columns: the first guesses are
    // linear again), by a run without individual time steps (8 columns: the bins' slots start
    // empty) or with them (13 columns, 16 with a potential formulation: a run without them drops
    // the bins' slots).
    const auto &ao = sd.fields["restart/aux"];
    const size_t n = ao.size() / old_n;
    aux_conv.assign(n * na, 0.0);
    for (size_t p = 0; p < n; ++p) {
      std::copy_n(&ao[p * old_n], std::min(old_n, na), &aux_conv[p * na]);
      if (old_n == aDlnhDtPrev) {
        aux_conv[p * na + aDlnhDtPrev] = ao[p * old_n + aDlnhDt];
        aux_conv[p * na + aThPrev] = ao[p * old_n + aTh];
      }
    }
    aux = &aux_conv;
    bins = old_n >= na ? PETSC_TRUE : PETSC_FALSE;
    sd.fields.erase("restart/aux");  // the converted copy replaces it
  }
  const auto *rate = need("restart/rate", (int)lay_.nvar), *m = need("m", 1), *flag = need("restart/flag", 1);
  PetscCheck(state && aux && rate && m && flag, m_.comm, PETSC_ERR_FILE_UNEXPECTED,
             "-restart %s: not a restart snapshot of this configuration (needs /restart/state with %" PetscInt_FMT " components; same -eos_type and -av_switch as the run that wrote it)",
             file.c_str(), lay_.nvar);
  PetscCheck(sd.meta.dim == par_.dim, m_.comm, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: written with -dim %" PetscInt_FMT ", run has -dim %" PetscInt_FMT,
             file.c_str(), sd.meta.dim, par_.dim);
  {  // every row a state the run can go on from (the state guard's test of each step)
    const auto *rho = need("rho", 1);
    BadParticle bad;
    FindBadParticle(lay_, sd.nlocal, state->data(), aux->data(), m->data(), rho ? rho->data() : nullptr, 1, sd.ids.data(), sd.row_start, &bad);
    PetscInt64 gmin = bad.gid;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &gmin, 1, MPIU_INT64, MPI_MIN, m_.comm));
    if (gmin != kNoParticle) PetscCall(ShareBadParticle(m_.comm, gmin, &bad));
    PetscCheck(gmin == kNoParticle, m_.comm, PETSC_ERR_FILE_UNEXPECTED, "-restart %s: row %lld, %s", file.c_str(), (long long)bad.row,
               bad.Describe().c_str());
  }
  // Only the restart group and the masses go into the swarm: the output fields are let go before it grows.
  for (auto it = sd.fields.begin(); it != sd.fields.end();)
    it = it->first == "m" || it->first.compare(0, 8, "restart/") == 0 ? std::next(it) : sd.fields.erase(it);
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
  PetscCall(store_.Create(m_.comm, m_.dom, m_.grid_lo, m_.grid_hi, m_.cell_min, lay_.nvar, lay_.naux, m_.Prefix()));
  {
    std::vector<PetscInt> fl(sd.nlocal);
    for (PetscInt p = 0; p < sd.nlocal; ++p) fl[p] = (PetscInt)(*flag)[p];
    PetscCall(store_.Add(sd.nlocal, state->data(), sd.ids.data(), m->data(), fl.data(), aux->data()));
  }
  PetscInt n;
  PetscCall(store_.LocalSize(&n));
  SwarmField<PetscReal> rt;
  PetscCall(rt.Get(store_.swarm, fields::kRate));
  std::copy(rate->begin(), rate->end(), rt.data() + (n - sd.nlocal) * lay_.nvar);
  PetscCall(rt.Restore());
  // The swarm holds the particles now: the rows read go before the migration allocates its buffers.
  sd.fields.clear();
  std::vector<PetscInt64>().swap(sd.ids);
  std::vector<PetscReal>().swap(aux_conv);
  PetscCall(st_.Migrate());
  PetscCall(st_.Resume(sd.meta.time, sd.meta.step, R("dt_next"), bins));
  next_output_ = R("next_output");
  output_index_ = (PetscInt)I("output_index");
  PetscFunctionReturn(0);
}

}  // namespace spmhd
