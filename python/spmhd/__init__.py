"""spmhd from Python.

Reading output (numpy and h5py only):

    snap = spmhd.read_snapshot("out/orszag_tang")        # a file, or a directory: its newest snapshot
    snap["rho"], snap.time, snap.dim, snap.attrs, snap.units["rho"]
    diag = spmhd.read_diagnostics("out/orszag_tang")     # diagnostics.csv as named numpy columns
    diag["time"], diag["etot"], diag.columns

Running a module from a petsc4py program (petsc4py, the compiled extension spmhd._spmhd):

    import sys, petsc4py; petsc4py.init(sys.argv)
    from petsc4py import PETSc
    m = spmhd.Module(PETSc.COMM_WORLD, options={"setup": "orszag_tang", "nx": 64})
    m.set_from_options(); m.set_up()
    while m.time < 0.5: m.step()
    with m.state() as U: ...                              # the packed state, a zero-copy PETSc.Vec

See spmhd.Module and docs/python.md.
"""
from .io import Diagnostics, Snapshot, read_diagnostics, read_snapshot, snapshot_paths

__all__ = ["Diagnostics", "Module", "Snapshot", "read_diagnostics", "read_snapshot", "snapshot_paths"]


def __getattr__(name):
    # The binding needs petsc4py: imported on first use, so that the readers work without it.
    if name == "Module":
        from .module import Module

        return Module
    raise AttributeError(f"module 'spmhd' has no attribute {name!r}")
