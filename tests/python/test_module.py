"""spmhd.Module from a petsc4py program on 2 ranks (tests/python/python.sh module):
- the Orszag-Tang ICs of -ic FILE handed over by set_particles on an uneven split (rank 0 the first
  30% of the rows, rank 1 the rest, reversed), then run() with the command line's options: the
  snapshots are compared with the driver's by python.sh;
- a second module (prefix s_) from its own setup: layout, swarm, TS, the zero-copy state Vec, step(),
  external rates (uniform acceleration g: the momentum changes by M g t; compute_rhs differs by g in
  the velocity slots only)."""
import sys

import petsc4py

petsc4py.init(sys.argv)
from petsc4py import PETSc  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

import spmhd  # noqa: E402

comm = PETSc.COMM_WORLD
rank, size = comm.getRank(), comm.getSize()
mpi = comm.tompi4py()
fail = 0


def check(name, ok, value):
    global fail
    ok = mpi.allreduce(bool(ok), op=MPI.LAND)
    PETSc.Sys.Print(("ok  " if ok else "FAIL"), name, "=", value)
    fail |= not ok


# 1. set_particles + run (options from the command line: -options_file ..., -setup caller).
with h5py.File(PETSc.Options().getString("ic"), "r") as f:
    g = f["PartType0"]
    N = len(g["Masses"])
    cut = int(0.3 * N)
    rows = np.arange(cut) if rank == 0 else np.arange(cut, N)[::-1]
    if size == 1:
        rows = np.arange(N)
    take = {k: g[k][()][rows] for k in ("Coordinates", "Velocities", "Masses", "InternalEnergy", "SmoothingLength",
                                       "ParticleIDs", "MagneticFluxDensities")}
    box, dim = f["Header"].attrs["BoxSize"], int(f["Header"].attrs["Dimension"])
m = spmhd.Module(comm)
m.set_particles(take["Coordinates"], take["Velocities"], take["Masses"], take["InternalEnergy"], take["SmoothingLength"],
                box=box, dim=dim, ids=take["ParticleIDs"], B=take["MagneticFluxDensities"])
m.set_from_options()
m.set_up()
m.run()
check("run: steps", m.steps == 10, m.steps)
m.destroy()

# 2. A module with its own setup and prefix.
s = spmhd.Module(comm, prefix="s_", options={"setup": "orszag_tang", "nx": 16, "quiet": True})
s.set_from_options()
s.set_up()
lay = s.layout
check("layout (x, v, u, B)", (lay["nvar"], lay["x"], lay["v"], lay["u"], lay["B"]) == (10, 0, 3, 6, 7), lay)
check("TS type", s.ts.getType() == "rk", s.ts.getType())
sw = s.swarm
check("swarm type", sw.getType() == "swarm", sw.getType())
n = sw.getLocalSize()
check("particles", mpi.allreduce(n) == 256, mpi.allreduce(n))
# Zero copy: what the state Vec writes, the swarm field "state" holds.
with s.state() as U:
    a = U.getArray()
    check("state Vec size", a.size == n * lay["nvar"], a.size)
    saved = a[lay["u"]] if n else 0.0
    if n:
        a[lay["u"]] = 12.5
st = sw.getField("state")
seen = st[lay["u"]] if n else 12.5
sw.restoreField("state")
check("state Vec writes the swarm field", seen == 12.5, seen)
with s.state() as U:
    if n:
        U.getArray()[lay["u"]] = saved
# External rates: a uniform acceleration g in x.
gx = 0.25


def gravity(t, state, mass, rates):
    rates[:, lay["v"]] += gx


mass = sw.getField("mass").copy()
sw.restoreField("mass")
M = mpi.allreduce(float(mass.sum()))


def momentum():
    with s.state() as U:
        v = U.getArray(readonly=True).reshape(-1, lay["nvar"])[:, lay["v"]]
        return mpi.allreduce(float(np.sum(mass * v)))


with s.state() as U:
    F0, F1 = U.duplicate(), U.duplicate()
    s.compute_rhs(s.time, U, F0)
    s.set_external_rates(gravity)
    s.compute_rhs(s.time, U, F1)
    f0, f1 = F0.getArray().reshape(-1, lay["nvar"]), F1.getArray().reshape(-1, lay["nvar"])
    ok = np.all(f1[:, lay["v"]] == f0[:, lay["v"]] + gx) and np.all(np.delete(f1 - f0, lay["v"], axis=1) == 0)
check("compute_rhs: external rates add g to dv_x/dt only", ok, gx)
p0, t0 = momentum(), s.time
for _ in range(5):
    s.step()
    mass = sw.getField("mass").copy()  # particles migrate: take the fields afresh
    sw.restoreField("mass")
dp = momentum() - p0
want = M * gx * (s.time - t0)
check("momentum change / (M g t) - 1 after 5 steps", abs(dp / want - 1) < 1e-10, dp / want - 1)
check("steps and time", s.steps == 5 and s.time > 0, (s.steps, s.time))
s.destroy()
sys.exit(fail)
