#!/usr/bin/env bash
# Time to solution at equal accuracy (issue 14's bar), 3D Sedov-Taylor blast: options/sedov.opts
# with the global step (-ts_leapfrog_individual 0) at each Courant factor of GCFL and with
# individual steps at each of ICFL, to t = 0.05 on RANKS ranks. Per run: wall time of the time loop
# (the shortest of REPS runs, the modes alternating), total energy error, shock radius error and
# the radial density L1 (as bench/individual_steps.sh computes them). Then, for each global run,
# the fastest individual run at least as accurate by the issue's measures: |energy error| no larger,
# |r_s error| no larger or within 2%, L1 within 1.1 times, and the ratio of the wall times.
#   bench/individual_steps_accuracy.sh [BUILD_DIR] [NX, default 42] [RANKS, default 2] [REPS, default 2]
#                                      [GCFL, default "0.1 0.15 0.2 0.25 0.3"] [ICFL, default "0.2 0.25 0.3 0.35 0.36"]
set -eu
B=${1:-build}; NX=${2:-42}; NP=${3:-2}; REPS=${4:-2}
GCFL=${5:-"0.1 0.15 0.2 0.25 0.3"}; ICFL=${6:-"0.2 0.25 0.3 0.35 0.36"}
here=$(cd "$(dirname "$0")/.." && pwd)
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
RS=$(awk 'BEGIN{printf "%.10f", exp(log(0.05^2 / 0.49359015) / 5)}')
g=($GCFL); i=($ICFL); runs=""; order=""
for c in $GCFL; do runs="$runs g:$c"; done
for c in $ICFL; do runs="$runs i:$c"; done
# the modes alternate within each repetition (this machine's speed drifts from one minute to the next)
for k in $(seq 0 $(( (${#g[@]} > ${#i[@]} ? ${#g[@]} : ${#i[@]}) - 1 ))); do
  [ $k -lt ${#g[@]} ] && order="$order g:${g[$k]}"
  [ $k -lt ${#i[@]} ] && order="$order i:${i[$k]}"
done
declare -A wall=()
for rep in $(seq 1 $REPS); do
  for r in $order; do
    m=${r%%:*}; c=${r##*:}; extra=""; [ $m = g ] && extra="-ts_leapfrog_individual 0"
    d=$W/$m$c; rm -rf $d
    mpiexec --allow-run-as-root --oversubscribe -n $NP "$B/bin/spmhd" -options_file "$here/options/sedov.opts" -nx $NX -sph_cfl $c $extra \
      -output_dir $d > $W/log 2>&1 || { tail -5 $W/log; exit 1; }
    wall[$r]="${wall[$r]:-} $(awk '/^run summary/ { print $(NF-1) }' $W/log)"
  done
done
printf "%-11s %-6s %-22s %-10s %-9s %-8s\n" mode cfl "wall s (each run)" "|dE|/E" "r_s err" L1
for r in $runs; do
  m=${r%%:*}; c=${r##*:}; d=$W/$m$c
  "$B/bin/spmhd-render" $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -o $d/sph.csv > /dev/null
  "$B/bin/spmhd-render" $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -reference sedov -o $d/exact.csv > /dev/null
  read -r rerr l1 <<<"$(paste -d, $d/sph.csv $d/exact.csv | awk -F, -v rs=$RS 'NR>1{k=NR-1; r[k]=$1; y[k]=$2; if(y[k]>y[kp]+0) kp=k; if($3>0){a=$2-$5; l1+=a<0?-a:a; n++}}
    END{off=0.5*(y[kp-1]-y[kp+1])/(y[kp-1]-2*y[kp]+y[kp+1]); printf "%+.4f %.4f", (r[kp]+off*(r[2]-r[1]))/rs-1, l1/n}')"
  de=$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; printf "%.3e", d<0?-d:d}' $d/diagnostics.csv)
  best=$(echo ${wall[$r]} | tr ' ' '\n' | sort -g | head -1)
  echo "$m $c $best $de $rerr $l1" >> $W/table
  printf "%-11s %-6s %-22s %-10s %-9s %-8s\n" $([ $m = g ] && echo global || echo individual) $c "$best (${wall[$r]# })" $de $rerr $l1
done
echo
echo "each global run against the fastest individual run at least as accurate (|dE| <= , |r_s err| <= or < 2%, L1 <= 1.1 x):"
awk '{m[NR]=$1; c[NR]=$2; w[NR]=$3; e[NR]=$4; r[NR]=($5<0?-$5:$5); l[NR]=$6}
  END{for(g=1;g<=NR;g++){ if(m[g]!="g") continue; bi=0
        for(i=1;i<=NR;i++){ if(m[i]!="i") continue
          if(e[i]<=e[g] && (r[i]<=r[g] || r[i]<0.02) && l[i]<=1.1*l[g] && (bi==0 || w[i]<w[bi])) bi=i }
        if(bi) printf "  global %-5s (%.2e, %.2f s)  individual %-5s (%.2e, %.2f s)  %.2f times less wall\n", c[g], e[g], w[g], c[bi], e[bi], w[bi], w[g]/w[bi]
        else printf "  global %-5s (%.2e, %.2f s)  no individual run as accurate\n", c[g], e[g], w[g] }}' $W/table
