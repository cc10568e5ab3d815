#!/usr/bin/env bash
# Time to solution (issue 13) on the 3D Orszag-Tang slab: the shipped options/orszag_tang.opts with
# -dim 3 -nx NX -nz NZ on NP ranks to t = 0.5 (as Phantom's orstang at N = 64 512). Prints the wall
# time, steps, RHS evaluations, the total energy error max_t |E(t) - E(0)|/E(0) (E = etot + eclean
# from diagnostics.csv), the mean h|div B|/|B| at the end, the peak resident memory per particle
# (largest rank's peak RSS x ranks / N), the particle-RHS evaluations per second and core over the
# wall clock and over the RHS's own events, and the share of each part of the run from -log_view.
#   bench/time_to_solution.sh [BUILD_DIR] [NX, 48] [NZ, 28] [NP, 2] [more options ...]
set -eu
B=${1:-build}; NX=${2:-48}; NZ=${3:-28}; NP=${4:-2}
shift $(( $# < 4 ? $# : 4 ))
here=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
/usr/bin/time -f "%e %M" -o "$W/time" mpiexec --allow-run-as-root --oversubscribe -n "$NP" "$B/bin/spmhd" \
  -options_file "$here/options/orszag_tang.opts" -dim 3 -nx "$NX" -nz "$NZ" -output_dir "$W/o" -quiet -log_view "$@" > "$W/log" 2>&1 ||
  { tail -5 "$W/log"; exit 1; }
read -r wall rss_kb < "$W/time"
N=$(awk '/^spmhd: setup/ { print $4 }' "$W/log")
awk -F, 'NR == 2 { e0 = $7 + $13 } NR > 1 { e = ($7 + $13 - e0) / e0; if (e < 0) e = -e; if (e > m) m = e; d = $11; t = $2 }
         END { printf "t_end %.4g  energy error %.3e  divB_mean(t_end) %.4g\n", t, m, d }' "$W/o/diagnostics.csv"
awk -v N="$N" -v np="$NP" -v wall="$wall" -v rss="$rss_kb" '
  /^spmhd: done/ { steps = $3; rhs = $5 }
  /^neighbour lists:/ { lists = $3; halos = $5; migr = $8 }
  /^Spmhd(Neighbours|Density|Force|Halo|Migrate|Output) / { t[$1] += $4 }
  END {
    printf "N %d  ranks %d  wall %.1f s  steps %d  RHS %d  list builds %d  halo builds %d  migrations %d\n", N, np, wall, steps, rhs, lists, halos, migr
    trhs = t["SpmhdNeighbours"] + t["SpmhdDensity"] + t["SpmhdForce"] + t["SpmhdHalo"]
    printf "part-RHS/s/core: wall clock %.3g, RHS events (neighbours + density + force + halo, as bench/throughput.sh) %.3g  peak RSS %.2f KiB/particle\n",
      rhs * N / wall / np, rhs * N / trhs / np, rss * np / N
    printf "share of wall:"; for (k in t) printf "  %s %.1f%%", substr(k, 6), 100 * t[k] / wall; printf "\n" }' "$W/log"
