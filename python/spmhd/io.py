"""Readers of spmhd output: snapshots (snap_NNNNN.h5) and diagnostics.csv, into numpy arrays.

Quantities are in code units: mass M, length L and time T as the setup chose them, with the
magnetic field in the units where the magnetic pressure is B^2 / (2 mu0), mu0 = -mhd_mu0 (1 by
default). Snapshot.units and Diagnostics.units give each quantity's unit in those terms.
"""
import os
import re
import shlex

import numpy as np


def _scalar(v):
    v = v.item() if hasattr(v, "item") else v
    return v.decode() if isinstance(v, bytes) else v


def _field_units(dim):
    """Unit of each snapshot field, written with M, L, T and mu0 for this dimension."""
    rho = f"M L^-{dim}"
    P = f"M L^{2 - dim} T^-2"
    B = f"(mu0 {P})^(1/2)"
    return {
        "id": "1", "x": "L", "v": "L T^-1", "m": "M", "h": "L", "rho": rho, "u": "L^2 T^-2", "P": P,
        "B": B, "divB": f"{B} L^-1", "curlB": f"{B} L^-1", "divB_err": "1", "alphaB": "1",
        "psi": f"{B} L T^-1", "A": f"{B} L", "phi": f"{B} L^2 T^-1",
        # Euler potentials with B = grad alpha x grad beta, in the setups' convention beta = z.
        "alpha_euler": f"{B} L", "beta_euler": "L",
    }


def snapshot_paths(directory):
    """The snap_NNNNN.h5 files of a directory, in index order."""
    names = [n for n in os.listdir(directory) if re.fullmatch(r"snap_\d+\.h5", n)]
    return [os.path.join(directory, n) for n in sorted(names, key=lambda n: int(n[5:-3]))]


class Snapshot:
    """One snapshot: fields[name] (rows in particle id order; N or N x 3), restart[name] (the restart
    group), attrs (every root attribute), time, step, dim, gamma, setup, options (the option string
    of the run), option(name) (its value), mu0, units[name]."""

    def __init__(self, path):
        import h5py

        self.path = path
        with h5py.File(path, "r") as f:
            self.attrs = {k: _scalar(v) for k, v in f.attrs.items()}
            if "particles" not in f:
                raise ValueError(f"{path}: not an spmhd snapshot (no group /particles)")
            self.fields = {k: f["particles"][k][()] for k in f["particles"]}
            self.restart = {k: f["restart"][k][()] for k in f["restart"]} if "restart" in f else {}
        for k in ("time", "step", "dim", "gamma"):
            if k not in self.attrs:
                raise ValueError(f"{path}: not an spmhd snapshot (no root attribute {k})")
        self.time = float(self.attrs["time"])
        self.step = int(self.attrs["step"])
        self.dim = int(self.attrs["dim"])
        self.gamma = float(self.attrs["gamma"])
        self.setup = str(self.attrs.get("setup", ""))
        self.options = str(self.attrs.get("options", ""))
        self.mu0 = float(self.option("mhd_mu0", 1.0))
        units = _field_units(self.dim)
        self.units = {k: units.get(k, "") for k in self.fields}

    def option(self, name, default=None):
        """Value of -name in the run's option string (the last one given wins), or default."""
        words, value = shlex.split(self.options), default
        key = "-" + name.lstrip("-")
        for i, w in enumerate(words):
            if w == key:
                value = words[i + 1] if i + 1 < len(words) and not re.match(r"-[A-Za-z_]", words[i + 1]) else ""
        return value

    def __getitem__(self, name):
        return self.fields[name]

    def __contains__(self, name):
        return name in self.fields

    def keys(self):
        return self.fields.keys()

    def __len__(self):
        return len(self.fields["id"])

    def __repr__(self):
        return f"Snapshot({self.path!r}, t={self.time:g}, step={self.step}, N={len(self)}, fields={sorted(self.fields)})"


def read_snapshot(path):
    """A snapshot file, or a directory (its newest snapshot)."""
    if os.path.isdir(path):
        paths = snapshot_paths(path)
        if not paths:
            raise FileNotFoundError(f"{path}: no snap_NNNNN.h5 in this directory")
        path = paths[-1]
    return Snapshot(path)


class Diagnostics:
    """diagnostics.csv: columns (names in file order), data (a numpy structured array, one row per
    line), d[name] (one column), units[name]."""

    _units = {"step": "1", "time": "T", "dt": "T", "ekin": "M L^2 T^-2", "eint": "M L^2 T^-2", "emag": "M L^2 T^-2",
              "etot": "M L^2 T^-2", "eclean": "M L^2 T^-2", "px": "M L T^-1", "py": "M L T^-1", "pz": "M L T^-1",
              "divB_mean": "1", "divB_max": "1"}

    def __init__(self, path):
        self.path = path
        self.data = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="ascii")
        self.data = np.atleast_1d(self.data)
        self.columns = list(self.data.dtype.names)
        self.units = {c: self._units.get(c, "") for c in self.columns}

    def __getitem__(self, name):
        return self.data[name]

    def __len__(self):
        return len(self.data)

    def __repr__(self):
        return f"Diagnostics({self.path!r}, rows={len(self)}, columns={self.columns})"


def read_diagnostics(path):
    """diagnostics.csv, or the directory holding it."""
    if os.path.isdir(path):
        path = os.path.join(path, "diagnostics.csv")
    return Diagnostics(path)
