#!/usr/bin/env python3
"""Orszag-Tang vortex initial conditions in the SWIFT HDF5 layout, for `spmhd -setup file -ic_file F`.

Written the way SWIFT's examples/MHDTests makeIC.py scripts write theirs (h5py; /Header, /RuntimePars,
/Units, /PartType0 with ParticleIDs 1..N), with the particles of spmhd's `-setup orszag_tang`: the
cubic lattice of nx x nx (x nz layers for --nz > 0, a 3D slab) points in the periodic box [0,1]^2
(x [0, nz/nx]), rho = 25/(36 pi), P = 5/(12 pi), gamma = 5/3, v = (-sin 2 pi y, sin 2 pi x, 0),
B = B0 (-sin 2 pi y, sin 4 pi x, 0), B0 = 1/sqrt(4 pi), A_z = B0 (cos(2 pi y)/(2 pi) + cos(4 pi x)/(4 pi))
(Orszag & Tang 1979; Price 2012). h = hfact (m/rho)^(1/dim) with the M4 kernel's hfact 1.2. Plain
Python floats (the C library's sin, cos, pow), so the file reproduces `-setup orszag_tang` bit for bit.

    python3 examples/ics/orszag_tang_ic.py --nx 128 -o ot.h5
    mpiexec -n 2 build/bin/spmhd -options_file options/orszag_tang.opts -setup file -ic_file ot.h5
"""
import argparse
import math

import h5py
import numpy as np


def lattice_ot(nx, nz, hfact):
    dim = 3 if nz > 0 else 2
    n = [nx, nx, nz if dim == 3 else 1]
    hi = [1.0, 1.0, nz / nx if dim == 3 else 1.0]
    dx = [hi[d] / n[d] if d < dim else 1.0 for d in range(3)]
    rho, P, gamma = 25.0 / (36.0 * math.pi), 5.0 / (12.0 * math.pi), 5.0 / 3.0
    B0 = 1.0 / math.sqrt(4 * math.pi)
    N = n[0] * n[1] * n[2]
    vol = 1.0
    for d in range(dim):
        vol *= hi[d]
    m = rho * vol / N
    h = hfact * (m / rho) ** (1.0 / dim)
    u = P / ((gamma - 1) * rho)
    pos, vel, B, A = [], [], [], []
    for k in range(n[2]):
        for j in range(n[1]):
            for i in range(n[0]):
                ijk = (i, j, k)
                x = [0.0 + (ijk[d] + 0.5) * dx[d] if d < dim else 0.0 for d in range(3)]
                pos.append(x)
                vel.append([-math.sin(2 * math.pi * x[1]), math.sin(2 * math.pi * x[0]), 0.0])
                B.append([-B0 * math.sin(2 * math.pi * x[1]), B0 * math.sin(4 * math.pi * x[0]), 0.0])
                A.append([0.0, 0.0, B0 * (math.cos(2 * math.pi * x[1]) / (2 * math.pi) + math.cos(4 * math.pi * x[0]) / (4 * math.pi))])
    return dim, hi, np.array(pos), np.array(vel), np.full(N, m), np.full(N, u), np.full(N, h), np.array(B), np.array(A)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nx", type=int, default=128, help="particles along x and y (default 128)")
    ap.add_argument("--nz", type=int, default=0, help="layers along z: 0 for 2D (default), > 0 for the 3D slab")
    ap.add_argument("--hfact", type=float, default=1.2, help="h = hfact (m/rho)^(1/dim) (default 1.2, the M4 kernel's)")
    ap.add_argument("-o", "--output", default="orszag_tang_ic.h5", help="output file")
    a = ap.parse_args()
    dim, box, pos, vel, m, u, h, B, A = lattice_ot(a.nx, a.nz, a.hfact)
    N = len(m)
    with h5py.File(a.output, "w") as f:
        g = f.create_group("/Header")
        g.attrs["BoxSize"] = box
        g.attrs["NumPart_Total"] = [N, 0, 0, 0, 0, 0]
        g.attrs["NumPart_Total_HighWord"] = [0, 0, 0, 0, 0, 0]
        g.attrs["NumPart_ThisFile"] = [N, 0, 0, 0, 0, 0]
        g.attrs["Time"] = 0.0
        g.attrs["NumFilesPerSnapshot"] = 1
        g.attrs["MassTable"] = [0.0] * 6
        g.attrs["Flag_Entropy_ICs"] = 0
        g.attrs["Dimension"] = dim
        f.create_group("/RuntimePars").attrs["PeriodicBoundariesOn"] = 1
        g = f.create_group("/Units")
        for k in ("Unit length in cgs (U_L)", "Unit mass in cgs (U_M)", "Unit time in cgs (U_t)",
                  "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)"):
            g.attrs[k] = 1.0
        g = f.create_group("/PartType0")
        g.create_dataset("Coordinates", data=pos, dtype="d")
        g.create_dataset("Velocities", data=vel, dtype="d")
        g.create_dataset("Masses", data=m, dtype="d")
        g.create_dataset("InternalEnergy", data=u, dtype="d")
        g.create_dataset("SmoothingLength", data=h, dtype="d")
        g.create_dataset("ParticleIDs", data=np.arange(1, N + 1), dtype="L")
        g.create_dataset("MagneticFluxDensities", data=B, dtype="d")
        g.create_dataset("MagneticVectorPotentials", data=A, dtype="d")
    print(f"wrote {a.output}: {N} particles, dim {dim}, box {box}")


if __name__ == "__main__":
    main()
