#!/usr/bin/env bash
# Scaling (issue 13 item 6) on the 3D Orszag-Tang slab as shipped (options/orszag_tang.opts -dim 3,
# close-packed, -nz 28 layers) at N ~ 1e4, 1e5, 1e6: the cost of a step per particle on 1 rank
# (core-microseconds per particle and step), and on 2 ranks with the parallel efficiency
# t(1 rank) / (2 t(2 ranks)). A step's time is the sum of its parts from -log_view (neighbour
# search, density, force, halo, migration; the largest rank's), over STEPS steps after the first.
#   bench/scaling.sh [BUILD_DIR] [NX list, default "19 60 190"] [ranks list, default "1 2"]
set -eu
B=${1:-build}; NXS=${2:-"19 60 190"}; RANKS=${3:-"1 2"}
here=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
printf "%-9s %-5s %-6s %-12s %-22s %-10s\n" N ranks steps "s/step" "core-us/particle/step" efficiency
for nx in $NXS; do
  t1=""
  for np in $RANKS; do
    steps=$(( nx > 100 ? 4 : 12 ))
    for s in 1 $((steps + 1)); do
      mpiexec --allow-run-as-root --oversubscribe -n $np "$B/bin/spmhd" -options_file "$here/options/orszag_tang.opts" -dim 3 -nx $nx -nz 28 \
        -max_steps $s -output_dt 0 -output_dir "$W/o" -quiet -log_view > "$W/log$s" 2>&1 || { tail -5 "$W/log$s"; exit 1; }
    done
    N=$(awk '/^spmhd: setup/ { print $4 }' "$W/log1")
    part() { awk '/^Spmhd(Neighbours|Density|Force|Halo|Migrate) / { t += $4 } END { printf "%.6f", t }' "$1"; }
    ts=$(awk -v a=$(part "$W/log1") -v b=$(part "$W/log$((steps + 1))") -v n=$steps 'BEGIN { printf "%.5f", (b - a) / n }')
    [ -z "$t1" ] && t1=$ts
    awk -v N=$N -v np=$np -v n=$steps -v ts=$ts -v t1=$t1 'BEGIN {
      printf "%-9d %-5d %-6d %-12.4f %-22.3f %-10.3f\n", N, np, n, ts, 1e6 * ts * np / N, t1 / (np * ts) }'
  done
done
