#!/usr/bin/env bash
# Individual against global time steps (issue 14) on the 3D Sedov-Taylor blast, options/sedov.opts
# (individual steps, as shipped) against the same file with the global step
# (-ts_leapfrog_individual 0; both at -sph_cfl 0.3), at N ~ 1e5 and 5e5,
# 2 ranks, to t = 0.05. Per run: particle-RHS evaluations, force pairs (the run summary's: each
# pair once per pass), wall time of the time loop (the run summary's), the shock radius (peak of
# the binned density, parabola through the peak bin) against the exact r_s = 0.34747, the L1 of the binned density against the exact profile (100 bins to
# r = 0.5, mean over the bins holding particles), the total energy error, peak resident memory of
# the largest rank, and for individual steps the particle steps per bin.
# With REPS > 1 each pair of runs is repeated, global and individual alternating, and the wall
# column is the shortest time (every run's time follows; the other columns are the same each time).
#   bench/individual_steps.sh [BUILD_DIR] [NX list, default "42 71"] [ranks, default 2] [REPS, default 1]
set -eu
B=${1:-build}; NXS=${2:-"42 71"}; NP=${3:-2}; REPS=${4:-1}
here=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
RS=$(awk 'BEGIN{printf "%.10f", exp(log(0.05^2 / 0.49359015) / 5)}')
printf "%-8s %-11s %-9s %-12s %-11s %-9s %-9s %-9s %-9s %-8s\n" N steps substeps "particle-RHS" "pairs" "wall s" "r_s err" L1 "|dE|/E" "MiB/rank"
for nx in $NXS; do
  declare -A walls=()
  for rep in $(seq 1 $REPS); do
    for mode in global individual; do
      extra=""; [ $mode = global ] && extra="-ts_leapfrog_individual 0"
      rm -rf $W/$mode$nx
      /usr/bin/time -f "%M" -o $W/mem.$mode mpiexec --allow-run-as-root --oversubscribe -n $NP "$B/bin/spmhd" -options_file "$here/options/sedov.opts" \
        -nx $nx $extra -output_dir $W/$mode$nx > $W/log.$mode 2>&1 || { tail -5 $W/log.$mode; exit 1; }
      walls[$mode]="${walls[$mode]:-} $(awk '/^run summary/ { print $(NF-1) }' $W/log.$mode)"
    done
  done
  for mode in global individual; do
    d=$W/$mode$nx; cp $W/log.$mode $W/log; cp $W/mem.$mode $W/mem
    N=$(awk '/^spmhd: setup/ { print $4 }' $W/log)
    steps=$(awk '/^run summary/ { print $3 }' $W/log); wall=$(echo ${walls[$mode]} | tr ' ' '\n' | sort -g | head -1)
    if [ $mode = individual ]; then
      sub=$(sed -n 's/^individual time steps: \([0-9]*\) substeps.*/\1/p' $W/log)
      ev=$(sed -n 's/.* blocks, \([0-9]*\) particle evaluations.*/\1/p' $W/log)
    else
      sub=$steps; ev=$(awk -v n=$N '/^run summary/ { print $5 * n }' $W/log)
    fi
    "$B/bin/spmhd-render" $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -o $d/sph.csv > /dev/null
    "$B/bin/spmhd-render" $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -reference sedov -o $d/exact.csv > /dev/null
    read -r rerr l1 <<<"$(paste -d, $d/sph.csv $d/exact.csv | awk -F, -v rs=$RS 'NR>1{k=NR-1; r[k]=$1; y[k]=$2; if(y[k]>y[kp]+0) kp=k; if($3>0){a=$2-$5; l1+=a<0?-a:a; n++}}
      END{off=0.5*(y[kp-1]-y[kp+1])/(y[kp-1]-2*y[kp]+y[kp+1]); printf "%+.4f %.4f", (r[kp]+off*(r[2]-r[1]))/rs-1, l1/n}')"
    np=$(sed -n 's/^neighbour lists: .*; \([0-9]*\) force pairs$/\1/p' $W/log)
    de=$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; printf "%.2e", d<0?-d:d}' $d/diagnostics.csv)
    printf "%-8s %-11s %-9s %-12s %-11s %-9s %-9s %-9s %-9s %-8.0f\n" $N "$mode" $sub $ev $np $wall $rerr $l1 $de $(awk '{print $1/1024}' $W/mem)
    [ $mode = individual ] && sed -n 's/^particle steps per bin/         particle steps per bin/p' $W/log
    [ $REPS -gt 1 ] && echo "         wall of each run:${walls[$mode]}"
  done
  unset walls
done
