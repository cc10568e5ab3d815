#!/bin/bash
# coupling.sh BUILD_DIR EXAMPLE_DIR MPIEXEC CXX: installs BUILD_DIR into BUILD_DIR/coupling-prefix, builds
# the example against it with find_package(spmhd) twice, against the shared library (spmhd::spmhd's
# default) and the static one (-Dspmhd_USE_STATIC_LIBS=ON), runs each on 2 ranks (it asserts its own
# numbers) and compiles + links a one-file program with the flags of the installed spmhd.pc (shared)
# and spmhd-static.pc. Each executable must (or must not) need libspmhd.so. Any failing step fails the test.
set -euo pipefail
build=$1 example=$2 mpiexec=$3 cxx=$4
prefix=$build/coupling-prefix work=$build/coupling-work
rm -rf "$prefix" "$work"
mkdir -p "$work"

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in include/spmhd/spmhd.hpp lib/cmake/spmhd/spmhdConfig.cmake lib/cmake/spmhd/spmhdConfigVersion.cmake lib/pkgconfig/spmhd.pc \
         lib/pkgconfig/spmhd-static.pc lib/libspmhd.a lib/libspmhd.so bin/spmhd; do
  test -f "$prefix/$f" || { echo "FAIL install lacks $f"; exit 1; }
done
echo "ok   installed into $prefix"

# needs_so EXE yes|no: whether EXE needs libspmhd.so (the shared library) at run time.
needs_so() {
  if readelf -d "$1" | grep -q "NEEDED.*libspmhd\.so"; then got=yes; else got=no; fi
  [ "$got" = "$2" ] || { echo "FAIL $1 needs libspmhd.so: $got (want $2)"; exit 1; }
}
# Prefixed options for each module, plus unprefixed decoys that no module may read.
opts="-hydro_setup kelvin_helmholtz -hydro_nx 32 -ref_setup kelvin_helmholtz -ref_nx 32 -ref_ts_type rk -ref_ts_rk_type 4
      -lf_setup kelvin_helmholtz -lf_nx 32 -lf_ts_type leapfrog -hydro_quiet -ref_quiet -lf_quiet
      -setup sod -nx 8 -ts_type euler -dim 1"
for kind in shared static; do
  static=OFF; [ $kind = static ] && static=ON
  cmake -S "$example" -B "$work/build-$kind" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release -Dspmhd_USE_STATIC_LIBS=$static > "$work/configure-$kind.log"
  cmake --build "$work/build-$kind" > "$work/build-$kind.log"
  needs_so "$work/build-$kind/coupling" $([ $kind = shared ] && echo yes || echo no)
  echo "ok   example configured and built with find_package(spmhd) against the $kind library"
  "$mpiexec" --allow-run-as-root --oversubscribe -n 2 "$work/build-$kind/coupling" $opts | tee "$work/coupling-$kind.log"
  grep -q "coupling: all checks passed" "$work/coupling-$kind.log"
done

# pkg-config: one-file compile and link against the installed library.
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
pkg-config --exists spmhd
pkg-config --libs spmhd | grep -q -- "-lspmhd"
cat > "$work/pc.cpp" <<'CPP'
#include <spmhd/spmhd.hpp>
int main(int argc, char **argv) {
  PetscCall(PetscInitialize(&argc, &argv, nullptr, nullptr));
  Spmhd s;
  PetscCall(SpmhdCreate(PETSC_COMM_WORLD, &s));
  PetscCall(SpmhdSetOptionsPrefix(s, "pc_"));
  PetscCall(SpmhdSetFromOptions(s));
  SpmhdStateLayout lay;
  PetscCall(SpmhdGetStateLayout(s, &lay));
  PetscCall(PetscPrintf(PETSC_COMM_WORLD, "nvar %d\n", (int)lay.nvar));
  PetscCall(SpmhdDestroy(&s));
  PetscCall(PetscFinalize());
  return 0;
}
CPP
# kelvin_helmholtz, adiabatic, no switch: x, v, u -> 7 reals per particle. spmhd.pc links the shared
# library (with its run path), spmhd-static.pc the static one.
for pc in spmhd spmhd-static; do
  "$cxx" -std=c++17 "$work/pc.cpp" -o "$work/pc-$pc" $(pkg-config --cflags --libs $pc)
  needs_so "$work/pc-$pc" $([ $pc = spmhd ] && echo yes || echo no)
  out=$("$work/pc-$pc" -pc_setup kelvin_helmholtz)
  echo "$out"
  test "$out" = "nvar 7"
  echo "ok   one-file program compiled and linked with pkg-config --cflags --libs $pc"
done
