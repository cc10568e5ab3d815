"""spmhd.Module: one spmhd module on a communicator, driven from a petsc4py program.

The calls follow the C API of include/spmhd/spmhd.hpp (docs/coupling.md):

    m = Module(comm, prefix="hydro_", options={"setup": "orszag_tang", "nx": 64})
    m.set_particles(...)        # optional, before set_from_options: your own initial conditions
    m.set_from_options()        # every option of the module (with its prefix), its TS, DMDA, DMSwarm
    m.set_up()                  # the particles of -setup, of set_particles, or of -restart
    m.run()                     # either integrate to -t_final with snapshots and diagnostics
    m.step(dt)                  # or drive the steps (dt = 0: the module's stable step)
    m.swarm                     # the DMSwarm (PETSc.DMSwarm; getField("state") is zero-copy)
    with m.state() as U: ...    # the packed state as a zero-copy PETSc.Vec (n x layout["nvar"] reals)

Particles migrate between ranks after every step: take the swarm fields and the state afresh.
"""
import contextlib

import numpy as np
from petsc4py import PETSc

from . import _spmhd


class Module:
    def __init__(self, comm=None, prefix=None, options=None):
        """comm: a PETSc.Comm, an mpi4py communicator or None (PETSc.COMM_WORLD). prefix: the options
        prefix of everything the module reads. options: a dict {name: value} put into the PETSc
        options database under that prefix (set_options)."""
        comm = PETSc.COMM_WORLD if comm is None else comm
        self.comm = comm if isinstance(comm, PETSc.Comm) else PETSc.Comm(comm)
        self.prefix = prefix or ""
        self._m = _spmhd.Module(self.comm)
        if prefix:
            self._m.set_options_prefix(prefix)
        if options:
            self.set_options(options)

    def set_options(self, options):
        """Puts {name: value} into the PETSc options database with the module's prefix (name without
        the dash, e.g. {"nx": 64, "ts_type": "leapfrog", "quiet": True}); before set_from_options."""
        opts = PETSc.Options(self.prefix)
        for k, v in options.items():
            opts[k.lstrip("-")] = v

    def set_particles(self, x, v, m, u, h, box=None, lo=None, hi=None, dim=None, ids=None, B=None, A=None):
        """Hands over this rank's particles (any share of them; migration sorts them), before
        set_from_options: x, v (n x 3), m, u, h (n), optional ids (n distinct integers over all ranks,
        one contiguous range), B, A (n x 3). The periodic box: box (its size, from 0) or lo and hi.
        dim: the default dimension (-dim overrides), 3 if not given."""
        x = np.asarray(x, dtype=float).reshape(-1, 3)
        if box is not None:
            lo, hi = np.zeros(3), np.broadcast_to(np.asarray(box, dtype=float), (3,))
        if lo is None or hi is None:
            raise ValueError("set_particles: give box, or lo and hi")
        self._m.set_particles(3 if dim is None else int(dim), np.asarray(lo, float), np.asarray(hi, float), x,
                              np.asarray(v, float), np.asarray(m, float), np.asarray(u, float), np.asarray(h, float),
                              None if ids is None else np.asarray(ids, np.int64), B, A)

    def set_from_options(self):
        self._m.set_from_options()

    def set_up(self):
        self._m.set_up()

    def run(self):
        """Integrates to -t_final with snapshots, snapshots.xmf and diagnostics.csv in -output_dir."""
        self._m.run()

    def step(self, dt=0.0):
        """One step of size dt (dt <= 0: the stable step), then migration and the halo rebuild."""
        self._m.step(dt)

    def time_step(self):
        """The largest stable step (Courant and force criteria)."""
        return self._m.time_step()

    @property
    def time(self):
        return self._m.step_info()[2]

    @property
    def steps(self):
        return self._m.step_info()[0]

    @property
    def rhs_evaluations(self):
        return self._m.step_info()[1]

    @property
    def layout(self):
        """{name: first slot} of the packed state ("nvar": reals per particle; -1: not integrated)."""
        return self._m.layout()

    @property
    def swarm(self):
        """The module's DMSwarm (a PETSc.DMSwarm sharing the module's object): fields "state",
        "mass", "rate" (PETSC_REAL), "gid" (PETSC_INT64), "flag" (PETSC_INT)."""
        return self._m.swarm()

    @property
    def ts(self):
        """The PETSc.TS the module steps with."""
        return self._m.ts()

    def set_up_ts(self, ts):
        """Step with ts (a PETSc.TS of your own, any explicit type) instead of the module's TS."""
        self._m.set_up_ts(ts)

    @contextlib.contextmanager
    def state(self):
        """The packed state as a PETSc.Vec viewing the swarm field "state" (owned particles, nvar
        reals each; U.getArray() is a numpy view). Valid inside the with block only; no step then."""
        U = self._m.create_state()
        try:
            yield U
        finally:
            self._m.restore_state()
            U.destroy()

    def compute_rhs(self, t, U, F):
        """F = d(state)/dt at time t for the packed state U (PETSc.Vec of the state's layout)."""
        self._m.compute_rhs(t, U, F)

    def set_external_rates(self, fn):
        """fn(t, state, mass, rates) at every RHS evaluation: state (n x nvar, read-only), mass (n,
        read-only) and rates (n x nvar) view the module's arrays; add to rates in place. None: off."""
        self._m.set_external_rates(fn)

    def set_resistivity(self, fn):
        """eta(x) replacing -mhd_eta: fn(x) with x (n x 3, read-only) returns n values >= 0. None: off."""
        self._m.set_resistivity(fn)

    def write_snapshot(self, path):
        """A snapshot of the current state (the snap_NNNNN.h5 layout, with its .xmf)."""
        self._m.write_snapshot(path)

    def destroy(self):
        self._m.destroy()
