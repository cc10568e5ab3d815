#!/usr/bin/env python3
"""The Orszag-Tang vortex driven from Python, and the density cut along y = 0.3125 plotted with
matplotlib (the standard figure: Price 2012, J. Comput. Phys. 231, 759, fig. 9; Stone et al. 2008).

    mpiexec -n 2 python3 examples/python/orszag_tang.py -options_file options/orszag_tang.opts \\
        -nx 128 -t_final 0.5 -plot ot_cut.png

Every PETSc option on the command line reaches the module (petsc4py.init(sys.argv)). The script
steps the module itself (the same steps as `spmhd -options_file options/orszag_tang.opts`: the
stable step, the last one cut to end at -t_final), reads the kinetic energy from the zero-copy
state Vec, writes the final snapshot (-snapshot, default out/orszag_tang_py/final.h5) and plots the
particles within half a spacing of the cut (-plot, default ot_cut.png; -cut_y).
"""
import os
import sys

import petsc4py

petsc4py.init(sys.argv)
from petsc4py import PETSc  # noqa: E402

import numpy as np  # noqa: E402

import spmhd  # noqa: E402


def main():
    opts = PETSc.Options()
    snapshot = opts.getString("snapshot", "out/orszag_tang_py/final.h5")
    plot = opts.getString("plot", "ot_cut.png")
    cut_y = opts.getReal("cut_y", 0.3125)
    comm = PETSc.COMM_WORLD
    if "setup" not in opts:
        opts["setup"] = "orszag_tang"

    m = spmhd.Module(comm)
    m.set_from_options()
    m.set_up()
    t_final = opts.getReal("t_final", 0.5)
    while m.time < t_final - 1e-12 * max(1.0, t_final):
        m.step(min(m.time_step(), t_final - m.time))
        if m.steps % 50 == 0:
            PETSc.Sys.Print(f"step {m.steps:6d}  t = {m.time:.6f}")

    # Kinetic energy from the packed state, a zero-copy view of the swarm (owned particles only).
    lay = m.layout
    sw = m.swarm
    mass = sw.getField("mass").copy()
    sw.restoreField("mass")
    with m.state() as U:
        s = U.getArray(readonly=True).reshape(-1, lay["nvar"])
        v = s[:, lay["v"]:lay["v"] + 3]
        ekin = comm.tompi4py().allreduce(0.5 * float(np.sum(mass * np.sum(v * v, axis=1))))
    PETSc.Sys.Print(f"t = {m.time:.6f} after {m.steps} steps ({m.rhs_evaluations} RHS evaluations), E_kin = {ekin:.10e}")

    if comm.getRank() == 0:
        os.makedirs(os.path.dirname(snapshot) or ".", exist_ok=True)
    comm.barrier()
    m.write_snapshot(snapshot)
    m.destroy()
    if comm.getRank() != 0:
        return

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    snap = spmhd.read_snapshot(snapshot)
    x, rho = snap["x"], snap["rho"]
    half = 0.5 / np.sqrt(len(snap))  # half the mean particle spacing of the unit box
    sel = np.abs(x[:, 1] - cut_y) < half
    order = np.argsort(x[sel, 0])
    xs, rs = x[sel, 0][order], rho[sel][order]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(xs, rs, ".-", ms=3, lw=0.8)
    ax.set_xlabel("x")
    ax.set_ylabel(f"density [{snap.units['rho']}]")
    ax.set_title(f"Orszag-Tang, cut y = {cut_y:g}, t = {snap.time:.3f}, N = {len(snap)}")
    fig.tight_layout()
    fig.savefig(plot, dpi=120)
    print(f"density cut: {sel.sum()} particles, rho in [{rs.min():.4f}, {rs.max():.4f}], mean {rs.mean():.4f}; wrote {plot}")


if __name__ == "__main__":
    main()
