#!/usr/bin/env bash
# Install the Debian packages spmhd builds against: petsc-dev 3.18 (with hypre and HDF5),
# libsundials-dev 6.4 (with NVECTOR_PETSC), libhdf5-openmpi-dev, OpenMPI, CMake, g++, pkg-config,
# libpng-dev, and for the Python package (python/) and its tests python3-dev, python3-numpy,
# python3-h5py, python3-petsc4py (3.18, real scalars), python3-mpi4py, python3-pybind11 and
# python3-matplotlib (the plots of examples/).
# Does nothing when everything is already installed.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
pkgs=(petsc-dev libsundials-dev libhdf5-openmpi-dev openmpi-bin libopenmpi-dev cmake g++ make pkg-config libpng-dev
      python3-dev python3-numpy python3-h5py python3-petsc4py python3-petsc4py-real python3-mpi4py python3-pybind11
      python3-matplotlib)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && { echo "install-deps: all packages present"; exit 0; }
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
