#!/usr/bin/env bash
# Orszag-Tang with the vector potential, options/orszag_tang_vp.opts as shipped at -nx 64 (2 ranks),
# against the B formulation of options/orszag_tang.opts at -nx 64:
#   vp_orszag_tang.sh BUILD_DIR
# Density along y = 0.3125 at t = 0.5 (spmhd-render --profile x, 256 points): L1 difference over the mean
# 0.033 measured (0.068 at -nx 128, where B's own change from -nx 64 is 0.053), bound 0.06. Total energy
# (etot + eclean of diagnostics.csv), vector potential (Maxwell-stress force, not the derivative of
# E_mag(B = curl A): docs/vector_potential.md): +1.1e-3 at t = 0.5 (4.6e-3 with the heating of the difference
# curl's Y, before), bound 4e-3, and 8.6e-3 at most over the run (t = 0.32), bound 1.2e-2; the B formulation
# 1.4e-5, bound 1e-4.
source "$(dirname "$0")/common.sh"
# |etot + eclean - first| / first: at the last row (final) or the largest over the rows (max)
energy() { awk -F, -v w=$2 'NR==2{e=$7+$13} NR>1{d=($7+$13-e)/e; if(d<0)d=-d; if(d>m)m=d} END{printf "%.4e", w=="max"?m:d}' "$1/diagnostics.csv"; }

run $MPI -n 2 $BIN -options_file $O/orszag_tang.opts -nx 64 -quiet -output_dir $W/b
run $MPI -n 2 $BIN -options_file $O/orszag_tang_vp.opts -nx 64 -quiet -output_dir $W/vp
for f in b vp; do run $R $(ls $W/$f/snap_*.h5 | tail -1) --profile x -field rho -centre 0.5,0.3125,0 -o $W/$f.csv; done
check "final time, vector potential" $(awk -F, 'END{print $2}' $W/vp/diagnostics.csv) ">=" 0.49999
check "rho along y = 0.3125, vector potential vs B: L1 / mean" \
  $(paste -d, $W/b.csv $W/vp.csv | awk -F, 'NR>1{d=$2-$4; a+=d<0?-d:d; m+=$2} END{printf "%.4f", a/m}') "<" 0.06
check "|total energy change|, B formulation, largest" $(energy $W/b max) "<" 1e-4
check "|total energy change| at t = 0.5, vector potential" $(energy $W/vp final) "<" 4e-3
check "|total energy change|, vector potential, largest over the run" $(energy $W/vp max) "<" 1.2e-2
exit $fail
