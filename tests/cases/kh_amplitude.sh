#!/usr/bin/env bash
# Kelvin-Helmholtz as a measurement (issue 11 item 6): kh_amplitude.sh BUILD_DIR SOURCE_DIR PYTHON
# options/kelvin_helmholtz.opts as shipped (nx 128, to t = 2) and with -nx 64 and -nx 256, 2 ranks; the
# mode amplitude M(t) of v_y of McNally, Lyra & Passy (2012) from every snapshot (python/spmhd/
# kelvin_helmholtz.py, every 0.1), and the linear growth rate of the shipped smooth profile from an
# independent eigen-solve of the linearised compressible Euler equations (2.8319 converged at n = 1024
# collocation points). Figures and plots: docs/kelvin_helmholtz.md. Checks:
#   - M(0) = 0.01, the seed amplitude (the estimator's normalisation);
#   - the linear rate at n = 128 points within 0.3% of the converged 2.8319 (2.8282 measured);
#   - the early phase converged: nx 128 and 256 within 6.5% of each other up to t = 1.1 (4.9% measured,
#     at t = 1);
#   - M converges at t = 1.5 and 2: |M(256) - M(128)| below 0.9 |M(128) - M(64)| at both (0.0115
#     against 0.0375 and 0.0393 against 0.0770: ratios 0.31 and 0.51; with the viscosity switch's
#     floor at 0.02 instead of 0 the t = 2 difference grew, 0.029 -> 0.052);
#   - total energy to 5e-4 at every resolution (at most 3.3e-4 measured, all of it after t = 1);
#   - the SPH equations against the linear rate: with -kh_seed 1e-4 the mode stays linear to t = 2;
#     without artificial viscosity and conductivity (-av_switch none -av_alpha 0 -av_alpha_min 0
#     -av_beta 0 -ac_alpha 0) the growth rate of M over [1, 2] at nx 128 is within 2% of the linear
#     rate (2.842 against 2.828 at n = 128: 0.5%), and at least 3 times closer to it than at nx 64
#     (2.661; 12.5 measured). (With the file's dissipation: 2.43 and 2.66; docs/kelvin_helmholtz.md.)
# Runtime about 4 min on 2 cores (nx 256 is 3 min of it).
set -u -o pipefail
B=$1; S=$2; PY=${3:-python3}
BIN=$B/bin/spmhd
NAME=kh_amplitude; source "$(dirname "$0")/helpers.sh"
F=$S/options/kelvin_helmholtz.opts
run $MPI -n 2 $BIN -options_file $F -output_dir $W/nx128 -quiet
run $MPI -n 2 $BIN -options_file $F -nx 64 -output_dir $W/nx64 -quiet
run $MPI -n 2 $BIN -options_file $F -nx 256 -output_dir $W/nx256 -quiet
inviscid="-kh_seed 1e-4 -av_switch none -av_alpha 0 -av_alpha_min 0 -av_beta 0 -ac_alpha 0"
run $MPI -n 2 $BIN -options_file $F -nx 64 $inviscid -output_dir $W/s64 -quiet
run $MPI -n 2 $BIN -options_file $F $inviscid -output_dir $W/s128 -quiet
export PYTHONPATH=$S/python${PYTHONPATH:+:$PYTHONPATH}
run $PY -m spmhd.kelvin_helmholtz $W/nx64 $W/nx128 $W/nx256 -n 128 -csv $W/M.csv
cp $W/log $W/log.M; cat $W/log.M
run $PY -m spmhd.kelvin_helmholtz $W/s64 $W/s128 -fit 1 2 -n 128 -csv $W/S.csv
cp $W/log $W/log.S; grep -v "^  t = " $W/log.S
s_lin=$(sed -n 's/^linear growth rate of the smooth profile.*: \([^ ]*\)$/\1/p' $W/log.M)
# M of resolution nx at time t, from a CSV of nx,time,M
M() { awk -F, -v n=$2 -v t=$3 '$1 == n && ($2 - t)^2 < 1e-12 {print $3}' $1; }
check "|M(t = 0) / 0.01 - 1|, nx 128" $(absrel $(M $W/M.csv 128 0) 0.01) "<=" 1e-9
check "linear growth rate (n = 128) / converged 2.8319 - 1" $(absrel $s_lin 2.8319) "<=" 3e-3
early=$(awk -F, '$2 <= 1.1 + 1e-9 { if ($1 == 128) a[$2] = $3; if ($1 == 256) b[$2] = $3 }
  END { for (t in b) { d = (b[t] - a[t]) / b[t]; d = d < 0 ? -d : d; if (d > m) m = d }; print m }' $W/M.csv)
check "largest |M(256) - M(128)| / M(256) for t <= 1.1" $early "<=" 0.065
for t in 1.5 2; do
  d1=$(awk -v a=$(M $W/M.csv 64 $t) -v b=$(M $W/M.csv 128 $t) 'BEGIN{d=b-a; print d<0?-d:d}')
  d2=$(awk -v a=$(M $W/M.csv 128 $t) -v b=$(M $W/M.csv 256 $t) 'BEGIN{d=b-a; print d<0?-d:d}')
  check "t = $t: |M(256) - M(128)| / |M(128) - M(64)| ($d2 / $d1)" $(awk -v a=$d1 -v b=$d2 'BEGIN{print b/a}') "<=" 0.9
done
for nx in 64 128 256; do
  check "largest |E - E0| / E0, nx $nx" $(awk -F, 'NR==2{e0=$7} NR>1{d=($7-e0)/e0; d=d<0?-d:d; if(d>m)m=d} END{print m}' $W/nx$nx/diagnostics.csv) "<=" 5e-4
done
rate() { sed -n "s/^growth rate of M over \[1, 2\]: \([^ ]*\) .*(nx $1)$/\1/p" $W/log.S; }
r64=$(rate 64); r128=$(rate 128)
check "inviscid, seed 1e-4: |rate over [1, 2] / linear rate - 1|, nx 128" $(absrel $r128 $s_lin) "<=" 0.02
check "inviscid, seed 1e-4: |rate - linear rate|, nx 64 / nx 128" $(awk -v a=$r64 -v b=$r128 -v s=$s_lin 'BEGIN{x=a-s; y=b-s; x=x<0?-x:x; y=y<0?-y:y; print x/(y>1e-12?y:1e-12)}') ">=" 3
exit $fail
