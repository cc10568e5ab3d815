#!/usr/bin/env bash
# Install the Debian packages spmhd builds against (petsc-dev 3.18 with hypre + HDF5,
# SUNDIALS 6.4 with NVECTOR_PETSC, HDF5 for OpenMPI, OpenMPI, CMake, g++, pkg-config, libpng).
# Pass --plot to also install python3-matplotlib and python3-h5py for the plotting scripts.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
pkgs=(petsc-dev libsundials-dev libhdf5-openmpi-dev openmpi-bin libopenmpi-dev cmake g++ make pkg-config libpng-dev)
if [ "${1:-}" = "--plot" ]; then pkgs+=(python3-matplotlib python3-h5py python3-numpy); fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${pkgs[@]}"
