#!/usr/bin/env python3
"""Overlay a snapshot's particles, its SPH profile and a reference along one axis.

    python3 examples/plot_profiles.py out/sod --field rho --reference sod -o sod_rho.png
    python3 examples/plot_profiles.py SNAP.h5 --field P --ref-csv my_reference.csv -o P.png

SNAPSHOT is a snap_*.h5 file or a directory (its last snap_*.h5). The particles are read with h5py;
the interpolated profile and, with --reference sod, the exact Riemann solution (Toro 2009) come from
`spmhd-render --profile AXIS` (CSV: coordinate, value). --ref-csv overlays any CSV of the same form.
Needs Debian's python3-matplotlib and python3-h5py (`bash scripts/install-deps.sh`).
"""
import argparse
import csv
import glob
import os
import subprocess
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

VECTORS = {"vx": ("v", 0), "vy": ("v", 1), "vz": ("v", 2), "Bx": ("B", 0), "By": ("B", 1), "Bz": ("B", 2)}


def resolve(path):
    if os.path.isdir(path):
        snaps = sorted(glob.glob(os.path.join(path, "snap_*.h5")))
        if not snaps:
            sys.exit(f"plot_profiles: no snap_*.h5 in {path}")
        return snaps[-1]
    return path


def particle_field(f, field):
    p = f["particles"]
    if field in VECTORS:
        name, c = VECTORS[field]
        if name not in p:
            sys.exit(f"plot_profiles: --field {field}: the snapshot has no /particles/{name}")
        return p[name][:, c]
    if field == "Bmag":
        b = p["B"][:]
        return (b ** 2).sum(axis=1) ** 0.5
    if field not in p:
        sys.exit(f"plot_profiles: --field {field}: the snapshot has no /particles/{field}")
    return p[field][:]


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return [float(r[0]) for r in rows[1:]], [float(r[1]) for r in rows[1:]], rows[0]


def render_profile(render, snap, axis, field, out, npts, reference=None):
    cmd = [render, snap, "--profile", axis, "-field", field, "-profile_npts", str(npts), "-o", out]
    if reference:
        cmd += ["-reference", reference]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return read_csv(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snapshot")
    ap.add_argument("--field", default="rho")
    ap.add_argument("--axis", default="x", choices=["x", "y", "z"])
    ap.add_argument("--render", default="build/bin/spmhd-render", help="spmhd-render executable")
    ap.add_argument("--npts", type=int, default=400, help="points of the interpolated profile")
    ap.add_argument("--reference", choices=["sod"], help="exact solution written by spmhd-render -reference")
    ap.add_argument("--ref-csv", help="reference CSV (coordinate, value) to overlay")
    ap.add_argument("--no-profile", action="store_true", help="particles only, no spmhd-render call")
    ap.add_argument("-o", "--output", default="profile.png")
    a = ap.parse_args()

    snap = resolve(a.snapshot)
    ax_i = "xyz".index(a.axis)
    with h5py.File(snap, "r") as f:
        x = f["particles"]["x"][:, ax_i]
        y = particle_field(f, a.field)
        t = float(f.attrs["time"])
        setup = f.attrs.get("setup", b"")
        setup = setup.decode() if isinstance(setup, bytes) else str(setup)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(x, y, ".", ms=2, color="0.6", label="particles")
    base = os.path.splitext(a.output)[0]
    if not a.no_profile:
        s, v, _ = render_profile(a.render, snap, a.axis, a.field, base + "_sph.csv", a.npts)
        ax.plot(s, v, "-", color="tab:blue", lw=1.5, label="SPH interpolation (spmhd-render)")
    if a.reference:
        s, v, _ = render_profile(a.render, snap, a.axis, a.field, base + "_exact.csv", a.npts, a.reference)
        ax.plot(s, v, "-", color="k", lw=1, label=f"exact ({a.reference})")
    if a.ref_csv:
        s, v, hdr = read_csv(a.ref_csv)
        ax.plot(s, v, "--", color="tab:red", lw=1, label=os.path.basename(a.ref_csv))
    ax.set_xlabel(a.axis)
    ax.set_ylabel(a.field)
    ax.set_title(f"{setup}  t = {t:.4g}")
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    print(f"plot_profiles: wrote {a.output}")


if __name__ == "__main__":
    main()
