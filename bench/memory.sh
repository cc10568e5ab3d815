#!/usr/bin/env bash
# Memory per particle (issue 13 item 4): peak resident set of the 3D Orszag-Tang slab as shipped
# (options/orszag_tang.opts, constrained cleaning, leapfrog) with -dim 3 -nx NX -nz 25 on one rank,
# 2 steps and the two snapshots (t = 0 and the stop), divided by N. With valgrind installed and
# MASSIF=1, it also prints the heap at the peak and at the last step, by owner (massif, the same
# run; slow: use NX <= 64).
#   bench/memory.sh [BUILD_DIR, build] [NX, 200] [more options ...]
#   NX 200: N = 1 000 000; NX 632: N = 1e7 (8.9 GiB at 0.90 KiB per particle).
set -eu
B=${1:-build}; NX=${2:-200}
shift $(( $# < 2 ? $# : 2 ))
here=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
run=("$B/bin/spmhd" -options_file "$here/options/orszag_tang.opts" -dim 3 -nx "$NX" -nz 25 -max_steps 2 -output_dt 0 -output_dir "$W/o" -quiet "$@")
/usr/bin/time -f "%e %M" -o "$W/time" "${run[@]}" > "$W/log" 2>&1 || { tail -5 "$W/log"; exit 1; }
read -r wall rss_kb < "$W/time"
N=$(awk '/^spmhd: setup/ { print $4 }' "$W/log")
awk -v N="$N" -v rss="$rss_kb" -v wall="$wall" 'BEGIN { printf "N %d  1 rank  wall %.1f s  peak RSS %.1f MiB = %.3f KiB per particle\n", N, wall, rss / 1024, rss / N }'
if [ "${MASSIF:-0}" = 1 ] && command -v valgrind > /dev/null; then
  rm -rf "$W/o"
  valgrind --tool=massif --massif-out-file="$W/ms" --depth=6 --threshold=1 "${run[@]}" > /dev/null 2>&1
  ms_print "$W/ms" | awk -v N="$N" '
    /^ +[0-9]+ +[0-9,]+ +[0-9,]+ +[0-9,]+/ { gsub(",", "", $3); last = $3 }
    /\(peak\)/ { peak = 1 }
    /^(->|\| ->)/ && peak == 1 && !done { b = $2; gsub(/[(),B]/, "", b); sub(/^.*: /, ""); printf "  %8.1f B/particle  %s\n", b / N, substr($0, 1, 110) }
    /^-{20}/ && peak == 1 && seen++ > 1 { done = 1 }' | head -40
fi
