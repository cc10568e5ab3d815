"""Measures that the headers of shipped options files state, from a run directory's snapshots
(case.shipped_files, tests/cases/shipped.sh):
    python3 shipped_measures.py rotor DIR     # mhd_rotor.opts: the disc's angular momentum and aspect
    python3 shipped_measures.py lattice DIR   # lattice_3d.opts: neighbours within 2h
    python3 shipped_measures.py blast DIR     # mhd_blast.opts: the cavity's and the hot region's extents
Each prints "name: value" lines."""
import glob
import sys

import h5py
import numpy as np


def load(path):
    """x, v, m, h of a snapshot, in particle-id order, and its attributes."""
    with h5py.File(path, "r") as f:
        g = f["particles"]
        order = np.argsort(g["id"][:])
        return (g["x"][:][order], g["v"][:][order], g["m"][:][order], g["h"][:][order], dict(f.attrs))


def snapshots(d):
    s = sorted(glob.glob(d + "/snap_*.h5"))
    if not s:
        sys.exit(f"shipped_measures.py: no snap_*.h5 in {d}")
    return s


def rotor(d):
    """The disc (r < 0.1 at t = 0, Balsara & Spicer 1999): its angular momentum sum m (x v_y - y v_x)
    at the last snapshot over that at t = 0, and the square root of the ratio of the largest to the
    smallest eigenvalue of its mass-weighted second moment of position (the spread along the long axis
    over that along the short one)."""
    s = snapshots(d)
    x0, v0, m0, _, _ = load(s[0])
    x, v, m, _, a = load(s[-1])
    disc = np.hypot(x0[:, 0], x0[:, 1]) < 0.1

    def ang(x, v):
        return np.sum(m[disc] * (x[disc, 0] * v[disc, 1] - x[disc, 1] * v[disc, 0]))

    def aspect(x):
        xc = x[disc, :2] - np.average(x[disc, :2], axis=0, weights=m[disc])
        w = np.linalg.eigvalsh((m[disc, None, None] * xc[:, :, None] * xc[:, None, :]).sum(0))
        return float(np.sqrt(w[-1] / w[0]))
    print(f"time: {float(a['time']):.6g}")
    print(f"disc particles: {int(disc.sum())}")
    print(f"angular momentum of the disc / initial: {ang(x, v) / ang(x0, v0):.6f}")
    print(f"aspect of the disc: {aspect(x):.6f}")


def lattice(d):
    """Neighbours within 2 h_i (the M4 support) of 400 particles drawn with a fixed seed, periodic
    distances in the snapshot's domain, not counting the particle itself: median and mean."""
    x, _, _, h, a = load(snapshots(d)[-1])
    L = np.array([float(a[f"domain_hi_{c}"]) - float(a[f"domain_lo_{c}"]) for c in "xyz"])
    sel = np.random.default_rng(1).choice(len(x), 400, replace=False)
    cnt = []
    for i in sel:
        dx = x - x[i]
        dx -= np.round(dx / L) * L
        cnt.append(np.count_nonzero((dx * dx).sum(1) < (2 * h[i]) ** 2) - 1)
    print(f"time: {float(a['time']):.6g}")
    print(f"median neighbours within 2h: {np.median(cnt):g}")
    print(f"mean neighbours within 2h: {np.mean(cnt):.4f}")


def blast(d):
    """The 2D MHD blast (Londrillo & Del Zanna 2000) at the last snapshot: the largest distance from
    the centre, along the initial field direction (1, 1)/sqrt(2) and across it, of the particles of
    the cavity (rho < 0.5) and of the hot region (P > 0.5)."""
    with h5py.File(snapshots(d)[-1], "r") as f:
        g = f["particles"]
        x, rho, P, t = g["x"][:, :2], g["rho"][:], g["P"][:], float(f.attrs["time"])
    along, across = np.array([1.0, 1.0]) / np.sqrt(2), np.array([-1.0, 1.0]) / np.sqrt(2)
    print(f"time: {t:.6g}")
    for name, sel in (("cavity rho < 0.5", rho < 0.5), ("hot region P > 0.5", P > 0.5)):
        print(f"{name} particles: {int(sel.sum())}")
        print(f"{name} along B: {np.abs(x[sel] @ along).max():.4f}")
        print(f"{name} across B: {np.abs(x[sel] @ across).max():.4f}")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("rotor", "lattice", "blast"):
        sys.exit(__doc__)
    {"rotor": rotor, "lattice": lattice, "blast": blast}[sys.argv[1]](sys.argv[2])
