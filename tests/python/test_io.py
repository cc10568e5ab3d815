"""spmhd.read_snapshot / read_diagnostics on a small Orszag-Tang run (tests/python/python.sh io)."""
import math
import sys

import numpy as np

import spmhd

d = sys.argv[1]
fail = 0


def check(name, ok, value):
    global fail
    print(("ok  " if ok else "FAIL"), name, "=", value)
    fail |= not ok


paths = spmhd.snapshot_paths(d)
check("snapshots in the directory", len(paths) == 3, len(paths))
snap = spmhd.read_snapshot(d)  # the newest
first = spmhd.read_snapshot(paths[0])
diag = spmhd.read_diagnostics(d)
check("newest snapshot", snap.path == paths[-1], snap.path)
check("particles", len(snap) == 256 and snap["x"].shape == (256, 3) and snap["B"].shape == (256, 3), len(snap))
check("ids in row order", np.array_equal(snap["id"], np.arange(256)), snap["id"][:4])
check("attributes", (snap.dim, snap.setup, snap.option("nx"), snap.mu0) == (2, "orszag_tang", "16", 1.0),
      (snap.dim, snap.setup, snap.option("nx"), snap.mu0))
check("gamma", abs(snap.gamma - 5 / 3) < 1e-15, snap.gamma)
check("units", (snap.units["rho"], snap.units["v"], snap.units["P"]) == ("M L^-2", "L T^-1", "M L^0 T^-2"),
      (snap.units["rho"], snap.units["v"], snap.units["P"]))
check("restart group", snap.restart["state"].shape[0] == 256, snap.restart["state"].shape)
# SPH density of the uniform lattice at t = 0: rho0 = 25/(36 pi) to 1e-3 (2.4e-4 measured).
rho0 = 25 / (36 * math.pi)
check("max |rho/rho0 - 1| at t = 0", np.max(np.abs(first["rho"] / rho0 - 1)) < 1e-3, np.max(np.abs(first["rho"] / rho0 - 1)))
check("diagnostics columns", diag.columns[:4] == ["step", "time", "dt", "ekin"] and "divB_max" in diag.columns, diag.columns)
check("diagnostics rows = steps + 1", len(diag) == snap.step + 1, (len(diag), snap.step))
check("last row time = snapshot time", diag["time"][-1] == snap.time, (diag["time"][-1], snap.time))
check("unit of etot", diag.units["etot"] == "M L^2 T^-2", diag.units["etot"])
# Total energy: |etot(t) - etot(0)| / etot(0) below 1e-4 over the run (2.3e-8 measured: RK4, constrained cleaning).
de = abs(diag["etot"][-1] - diag["etot"][0]) / diag["etot"][0]
check("relative energy change", de < 1e-4, de)
sys.exit(fail)
