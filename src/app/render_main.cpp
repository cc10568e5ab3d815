// spmhd-render: SPH maps of a snapshot to PNG, or 1D profiles to CSV (splash-style, Price 2007).
//   spmhd-render SNAPSHOT.h5|DIR [-field rho] [-o image.png] [-render column|slice] [-plane xy|xz|yz] ...
//   spmhd-render SNAPSHOT.h5 --profile x|y|z|r [-field rho] [-o profile.csv] [-reference sod|sedov]
//   spmhd-render -montage a.png b.png :c ... [-o panel.png] [-montage_cols N]   (tiles labelled a, b; c empty)
// -help lists every option with its default.
#include <petscsys.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/options_check.hpp"
#include "render/render.hpp"

static const char help[] =
    "spmhd-render: SPH rendering of spmhd snapshots (Price 2007, PASA 24, 159).\n"
    "Usage: spmhd-render SNAPSHOT.h5|DIR [-field F] [-o image.png] [options]   (DIR: its last snap_*.h5)\n"
    "       spmhd-render SNAPSHOT.h5 --profile x|y|z|r [-field F] [-o profile.csv]\n"
    "       spmhd-render -montage a.png b.png ... [-o panel.png] [-montage_cols N]\n\n";

namespace {

using namespace spmhd::render;

const char *const kModes[] = {"column", "slice"};
const char *const kPlanes[] = {"xy", "xz", "yz"};
const char *const kProfiles[] = {"none", "x", "y", "z", "r"};
const char *const kReferences[] = {"none", "sod", "sedov"};

// Prints the first error message once, on one line, and lets the error propagate.
PetscErrorCode OneLineError(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                            PetscErrorType p, const char *mess, void *ctx) {
  if (p == PETSC_ERROR_INITIAL) {
    std::fprintf(stderr, "spmhd-render: error: %s\n", mess && mess[0] ? mess : "(no message)");
    std::fflush(stderr);
  }
  return n;
}

struct Options {
  char snapshot[PETSC_MAX_PATH_LEN] = "", out[PETSC_MAX_PATH_LEN] = "", montage_first[PETSC_MAX_PATH_LEN] = "";
  PetscInt field = 0, mode = 0, plane = 0, profile = 0, reference = 0, kernel = 0;
  PetscBool kernel_set = PETSC_FALSE, log = PETSC_FALSE, normalise = PETSC_FALSE;
  PetscBool slice_set = PETSC_FALSE, vmin_set = PETSC_FALSE, vmax_set = PETSC_FALSE, centre_set = PETSC_FALSE;
  PetscBool region_set = PETSC_FALSE, rmax_set = PETSC_FALSE, montage = PETSC_FALSE, mode_set = PETSC_FALSE;
  PetscReal slice_pos = 0, vmin = 0, vmax = 1, centre[3] = {0, 0, 0}, region[4] = {0, 1, 0, 1}, rmax = 0;
  PetscInt npix[2] = {512, 0}, nnpix = 2, npts = 256, ncentre = 3, nregion = 4, montage_cols = 0;
};

PetscErrorCode GetOptions(Options *o) {
  PetscFunctionBegin;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "spmhd-render options", "Render");
  PetscCall(PetscOptionsString("-snapshot", "Snapshot file or directory (or the first argument)", "", o->snapshot,
                               o->snapshot, sizeof o->snapshot, nullptr));
  PetscCall(PetscOptionsEList("-field", "Field to render", "", kFieldNames, kNumFields, kFieldNames[0], &o->field,
                              nullptr));
  PetscCall(PetscOptionsString("-o", "Output file (default image.png, or profile.csv with --profile)", "", o->out,
                               o->out, sizeof o->out, nullptr));
  PetscCall(PetscOptionsEList("-render", "3D maps: column-integrated or cross-section", "", kModes, 2, kModes[0],
                              &o->mode, &o->mode_set));
  PetscCall(PetscOptionsEList("-plane", "Plane of the map (3D)", "", kPlanes, 3, kPlanes[0], &o->plane, nullptr));
  PetscCall(PetscOptionsReal("-slice_pos", "Cross-section position along the plane normal (default: domain centre)",
                             "", o->slice_pos, &o->slice_pos, &o->slice_set));
  PetscCall(PetscOptionsIntArray("-npix", "Pixels along x[,y] of the map (y: from the aspect ratio)", "", o->npix,
                                 &o->nnpix, nullptr));
  PetscCall(PetscOptionsRealArray("-region", "Map area xmin,xmax,ymin,ymax in plane coordinates (default: domain)",
                                  "", o->region, &o->nregion, &o->region_set));
  PetscCall(PetscOptionsBool("-log", "Logarithmic colour scale", "", o->log, &o->log, nullptr));
  PetscCall(PetscOptionsReal("-vmin", "Lower colour limit in field units (default: map minimum)", "", o->vmin,
                             &o->vmin, &o->vmin_set));
  PetscCall(PetscOptionsReal("-vmax", "Upper colour limit in field units (default: map maximum)", "", o->vmax,
                             &o->vmax, &o->vmax_set));
  PetscCall(PetscOptionsBool("-normalise", "Normalised interpolation, sum V A W / sum V W", "", o->normalise,
                             &o->normalise, nullptr));
  PetscCall(PetscOptionsEList("-kernel", "Kernel (default: the snapshot's -sph_kernel)", "",
                              spmhd::kernels::kTypeNames, spmhd::kernels::kNumTypes, spmhd::kernels::kTypeNames[0],
                              &o->kernel, &o->kernel_set));
  PetscCall(PetscOptionsEList("-profile", "1D profile to CSV instead of an image (--profile works too)", "",
                              kProfiles, 5, kProfiles[0], &o->profile, nullptr));
  PetscCall(PetscOptionsInt("-profile_npts", "Points (x|y|z) or radial bins (r) of the profile", "", o->npts,
                            &o->npts, nullptr));
  PetscCall(PetscOptionsRealArray("-centre", "Point the x|y|z line passes through, centre of r (default: box centre)",
                                  "", o->centre, &o->ncentre, &o->centre_set));
  PetscCall(PetscOptionsReal("-profile_rmax", "Outer radius of --profile r (default: half the smallest box side)",
                             "", o->rmax, &o->rmax, &o->rmax_set));
  PetscCall(PetscOptionsEList("-reference", "Write this exact solution at the profile points instead (sod: --profile x; sedov: --profile r)", "",
                              kReferences, 3, kReferences[0], &o->reference, nullptr));
  PetscCall(PetscOptionsString("-montage", "Tile the PNG files given after it (up to the next option; :TEXT an empty cell) into one panel",
                               "", o->montage_first, o->montage_first, sizeof o->montage_first, &o->montage));
  PetscCall(PetscOptionsInt("-montage_cols", "Tiles per row of the -montage panel (default: ceil(sqrt(n)))", "",
                            o->montage_cols, &o->montage_cols, nullptr));
  PetscOptionsEnd();
  // PETSc's own -log (write Log.0 at PetscFinalize) shares the name: ours has been read, drop it.
  PetscCall(PetscOptionsClearValue(nullptr, "-log"));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteProfile(const Options &o, const Particles &p) {
  PetscFunctionBegin;
  const std::string field = kFieldNames[o.field], out = o.out[0] ? o.out : "profile.csv";
  PetscCheck(!o.centre_set || o.ncentre == 3, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-centre takes x,y,z");
  double centre[3];
  for (int d = 0; d < 3; ++d) centre[d] = o.centre_set ? o.centre[d] : 0.5 * (p.lo[d] + p.hi[d]);
  PetscCheck(o.npts > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-profile_npts must be positive");
  std::vector<double> s, a;
  std::vector<PetscInt> count;
  std::string axis;
  if (o.profile == 4) {
    PetscCheck(o.reference != 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-reference sod needs --profile x");
    double rmax = o.rmax;
    if (!o.rmax_set) {
      rmax = HUGE_VAL;
      for (int d = 0; d < p.dim; ++d) rmax = std::min(rmax, 0.5 * (p.hi[d] - p.lo[d]));
    }
    PetscCall(RadialProfile(p, centre, rmax, o.npts, &s, &a, &count));
    if (o.reference == 2) {  // the exact blast at the bin centres, r from -centre (default the box centre)
      PetscCall(SedovExact(p, field, s, &a));
      count.clear();
    }
    axis = "r";
  } else {
    const int ax = (int)o.profile - 1;
    PetscCheck(ax < p.dim, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "--profile %s: the snapshot is %dD",
               kProfiles[o.profile], p.dim);
    PetscCheck(o.reference != 2, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-reference sedov needs --profile r");
    PetscCheck(o.reference == 0 || ax == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
               "-reference sod needs --profile x");
    // Points at cell centres of [lo, hi] along the axis, on the line through centre.
    std::vector<double> r(3 * o.npts);
    s.resize(o.npts);
    for (PetscInt k = 0; k < o.npts; ++k) {
      s[k] = p.lo[ax] + (k + 0.5) * (p.hi[ax] - p.lo[ax]) / o.npts;
      for (int d = 0; d < 3; ++d) r[3 * k + d] = d == ax ? s[k] : centre[d];
    }
    if (o.reference == 1) PetscCall(SodExact(p, field, s, &a));
    else PetscCall(InterpolatePoints(p, r, o.normalise, &a));
    axis = kProfiles[o.profile];
  }
  std::ofstream f(out);
  PetscCheck(f.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-o %s: cannot open for writing", out.c_str());
  f << axis << "," << field << (o.reference ? "_exact" : "") << (count.empty() ? "" : ",count") << "\n";
  char line[128];
  for (size_t k = 0; k < s.size(); ++k) {
    std::snprintf(line, sizeof line, "%.10g,%.10g", s[k], a[k]);
    f << line;
    if (!count.empty()) f << "," << count[k];
    f << "\n";
  }
  f.close();
  PetscCheck(!f.fail(), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "-o %s: write failed", out.c_str());
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "spmhd-render: wrote %s (%zu points)\n", out.c_str(), s.size()));
  PetscFunctionReturn(0);
}

PetscErrorCode WriteImage(const Options &o, const Particles &p) {
  PetscFunctionBegin;
  const std::string field = kFieldNames[o.field], out = o.out[0] ? o.out : "image.png";
  MapSpec spec;
  spec.mode = o.mode == 0 ? Mode::Column : Mode::Slice;
  // A 2D map is the field itself: neither a column nor a cross-section (InterpolateMap).
  PetscCheck(p.dim == 3 || !o.mode_set, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "-render %s: a %dD snapshot's map is the field itself (3D only)",
             kModes[o.mode], p.dim);
  PetscCheck(!o.slice_set || (p.dim == 3 && spec.mode == Mode::Slice), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "-slice_pos: only with -render slice on a 3D snapshot");
  const int planes[3][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}};
  spec.ia = planes[o.plane][0], spec.ib = planes[o.plane][1], spec.ic = planes[o.plane][2];
  spec.zslice = o.slice_set ? o.slice_pos : 0.5 * (p.lo[spec.ic] + p.hi[spec.ic]);
  spec.normalise = o.normalise;
  Grid g;
  PetscCheck(!o.region_set || o.nregion == 4, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-region takes xmin,xmax,ymin,ymax");
  g.x0 = o.region_set ? o.region[0] : p.lo[spec.ia], g.x1 = o.region_set ? o.region[1] : p.hi[spec.ia];
  g.y0 = o.region_set ? o.region[2] : p.lo[spec.ib], g.y1 = o.region_set ? o.region[3] : p.hi[spec.ib];
  PetscCheck(o.npix[0] > 0 && o.npix[0] <= 16384, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-npix %" PetscInt_FMT ": must be in 1..16384", o.npix[0]);
  g.nx = o.npix[0];
  g.ny = o.nnpix >= 2 && o.npix[1] > 0 ? o.npix[1]
                                       : std::max<PetscInt>(1, (PetscInt)std::lround(g.nx * (g.y1 - g.y0) / (g.x1 - g.x0)));
  PetscCheck(g.ny <= 16384, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-npix: %" PetscInt_FMT " rows is too many",
             g.ny);
  PetscCall(InterpolateMap(p, spec, &g));

  ImageSpec is;
  is.log = o.log;
  auto scaled = [&](double v) { return o.log ? std::log10(v) : v; };
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (double v : g.v)
    if (!o.log || v > 0) lo = std::min(lo, scaled(v)), hi = std::max(hi, scaled(v));
  PetscCheck(!o.log || !o.vmin_set || o.vmin > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-vmin %g: must be positive with -log", (double)o.vmin);
  PetscCheck(!o.log || !o.vmax_set || o.vmax > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-vmax %g: must be positive with -log", (double)o.vmax);
  PetscCheck(std::isfinite(lo) || (o.vmin_set && o.vmax_set), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "-field %s: no positive pixel value for -log (give -vmin and -vmax)", field.c_str());
  if (o.log) {  // a signed field: its non-positive pixels have no logarithm
    size_t nonpos = 0;
    for (double v : g.v) nonpos += !(v > 0);
    if (nonpos)
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "spmhd-render: -log: %zu of %zu pixels of %s are not positive (shown at the bottom of the scale)\n",
                            nonpos, g.v.size(), field.c_str()));
  }
  is.vmin = o.vmin_set ? scaled(o.vmin) : lo;
  is.vmax = o.vmax_set ? scaled(o.vmax) : hi;
  PetscCheck(is.vmax >= is.vmin, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-vmin/-vmax: vmin %g > vmax %g",
             is.vmin, is.vmax);
  char title[128];
  const char *axes = "xyz";
  if (p.dim == 2) std::snprintf(title, sizeof title, "%s  t=%.4g", field.c_str(), p.time);
  else if (spec.mode == Mode::Column)
    std::snprintf(title, sizeof title, "%s column  t=%.4g", field.c_str(), p.time);
  else std::snprintf(title, sizeof title, "%s %c=%.4g  t=%.4g", field.c_str(), axes[spec.ic], spec.zslice, p.time);
  is.title = title;
  is.bar_label = o.log ? "log10 " + field : field;
  PetscCall(WritePng(out, ComposeImage(g, is)));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "spmhd-render: wrote %s (%" PetscInt_FMT "x%" PetscInt_FMT
                        " map, %s in [%g, %g]%s)\n", out.c_str(), g.nx, g.ny, field.c_str(), is.vmin, is.vmax,
                        o.log ? " log10" : ""));
  PetscFunctionReturn(0);
}

// -montage: the PNGs in one panel (render.hpp's Montage layout), each labelled with its file name
// without directory and .png; a word ":TEXT" instead of a file is an empty cell labelled TEXT.
PetscErrorCode WriteMontage(const Options &o, const std::vector<std::string> &files) {
  PetscFunctionBegin;
  const std::string out = o.out[0] ? o.out : "panel.png";
  PetscCheck(std::any_of(files.begin(), files.end(), [](const std::string &f) { return f[0] != ':'; }), PETSC_COMM_SELF,
             PETSC_ERR_ARG_WRONG, "-montage: no PNG files given");
  PetscCheck(o.montage_cols >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-montage_cols %" PetscInt_FMT ": must not be negative (0: default)",
             o.montage_cols);
  const PetscInt n = (PetscInt)files.size();
  const PetscInt ncols = o.montage_cols > 0 ? o.montage_cols : (PetscInt)std::ceil(std::sqrt((double)n) - 1e-9);
  std::vector<Canvas> tiles(files.size(), Canvas(0, 0, {255, 255, 255}));
  std::vector<std::string> labels;
  for (size_t k = 0; k < files.size(); ++k) {
    if (files[k][0] == ':') {
      labels.push_back(files[k].substr(1));
      continue;
    }
    PetscCall(LoadPng(files[k], &tiles[k]));
    std::string name = files[k].substr(files[k].find_last_of('/') + 1);
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0) name.resize(name.size() - 4);
    labels.push_back(name);
  }
  const Canvas c = Montage(tiles, labels, (int)std::min(ncols, n));
  PetscCall(WritePng(out, c));
  PetscCall(PetscPrintf(PETSC_COMM_SELF, "spmhd-render: wrote %s (%dx%d, %" PetscInt_FMT " tiles in %" PetscInt_FMT " columns)\n",
                        out.c_str(), c.w, c.h, n, std::min(ncols, n)));
  PetscFunctionReturn(0);
}

// Options that nothing read (a misspelt name: the render would go on with the default) are an
// error; those PETSc itself reads at the end are not reported.
PetscErrorCode RefuseUnusedOptions() {
  PetscFunctionBegin;
  PetscInt n;
  char **names, **values;
  PetscCall(PetscOptionsLeftGet(nullptr, &n, &names, &values));
  std::string msg;
  for (PetscInt i = 0; i < n; ++i) {
    std::string name = names[i];
    for (char &c : name) c = (char)std::tolower((unsigned char)c);
    if (spmhd::ReadLater(name, "")) continue;
    msg += (msg.empty() ? "-" : ", -") + name;
  }
  PetscCall(PetscOptionsLeftRestore(nullptr, &n, &names, &values));
  PetscCheck(msg.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG, "unknown option%s %s (spmhd-render -help lists the options)",
             msg.find(',') != std::string::npos ? "s" : "", msg.c_str());
  PetscFunctionReturn(0);
}

PetscErrorCode RunRender(const char *positional, const std::string &stray, const std::vector<std::string> &montage_files) {
  PetscFunctionBegin;
  Options o;
  if (positional) PetscCall(PetscStrncpy(o.snapshot, positional, sizeof o.snapshot));
  PetscCall(GetOptions(&o));
  PetscBool help;
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  if (help) PetscFunctionReturn(0);
  PetscCall(RefuseUnusedOptions());
  PetscCheck(stray.empty(), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "argument '%s' is neither the snapshot (the first argument), an option's value nor a -montage file", stray.c_str());
  if (o.montage) {
    PetscCall(WriteMontage(o, montage_files));
    PetscFunctionReturn(0);
  }
  PetscCheck(o.snapshot[0], PETSC_COMM_SELF, PETSC_ERR_ARG_WRONG,
             "no snapshot given (usage: spmhd-render SNAPSHOT.h5|DIR [options]; -help lists them)");
  std::string path;
  PetscCall(ResolveSnapshotPath(o.snapshot, &path));
  Particles p;
  PetscCall(LoadParticles(path, kFieldNames[o.field], o.kernel_set ? spmhd::kernels::kTypeNames[o.kernel] : nullptr,
                          &p));
  if (o.profile) PetscCall(WriteProfile(o, p));
  else PetscCall(WriteImage(o, p));
  PetscFunctionReturn(0);
}

}  // namespace

int main(int argc, char **argv) {
  // The snapshot may be the first argument (PETSc skips arguments that are not options).
  const char *positional = argc > 1 && argv[1][0] != '-' ? argv[1] : nullptr;
  // PETSc 3.18 files "--profile" under its own name, not as -profile: drop one dash of "--name".
  std::vector<std::string> store(argv, argv + argc);
  std::vector<char *> args;
  for (std::string &a : store) {
    if (a.size() > 2 && a[0] == '-' && a[1] == '-' && std::isalpha((unsigned char)a[2])) a.erase(0, 1);
    args.push_back(a.data());
  }
  args.push_back(nullptr);
  // -montage takes every following word up to the next option (PETSc keeps only the first as its value).
  std::vector<std::string> montage_files;
  for (size_t k = 1; k < store.size(); ++k)
    if (store[k] == "-montage")
      for (size_t j = k + 1; j < store.size() && store[j][0] != '-'; ++j) montage_files.push_back(store[j]);
  // A word that follows neither an option (its value) nor -montage, past the first argument.
  std::string stray;
  for (size_t k = 2; k < store.size() && stray.empty(); ++k) {
    const std::string &w = store[k], &prev = store[k - 1];
    const bool word = w[0] != '-' || (w.size() > 1 && (std::isdigit((unsigned char)w[1]) || w[1] == '.'));  // (a negative number is a value)
    const bool after_option = prev[0] == '-' && !(prev.size() > 1 && (std::isdigit((unsigned char)prev[1]) || prev[1] == '.'));
    if (word && !after_option && std::find(montage_files.begin(), montage_files.end(), w) == montage_files.end()) stray = w;
  }
  char **pargv = args.data();
  PetscCall(PetscInitialize(&argc, &pargv, nullptr, help));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(PETSC_COMM_WORLD, &rank));
  PetscCall(PetscPushErrorHandler(OneLineError, nullptr));
  // Rank 0 does the work (the snapshot is read whole on one process); other ranks under mpiexec idle.
  const PetscErrorCode ierr = rank == 0 ? RunRender(positional, stray, montage_files) : 0;
  PetscCall(PetscPopErrorHandler());
  PetscCall(PetscFinalize());
  return ierr ? 1 : 0;
}
