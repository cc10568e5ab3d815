#!/usr/bin/env bash
# The headers of the shipped options files that no other case runs, measured on the files as shipped
# (2 ranks): shipped.sh BUILD_DIR SOURCE_DIR PYTHON
#   - current_loop.opts: E_mag(t = 2)/E_mag(0) = 0.9946 (diagnostics.csv), within 1e-3;
#   - mhd_rotor.opts: the disc keeps 32% of its angular momentum by t = 0.15 (0.3159) and its spread
#     along the long axis is 1.62 times that along the short one (1.6221): within 0.02 and 0.05
#     (tests/cases/shipped_measures.py);
#   - mhd_blast.opts: at t = 0.2 the cavity (rho < 0.5) reaches 0.30 from the centre along B and
#     0.21 across it, the hot region (P > 0.5) 0.45 and 0.16 (0.2966, 0.2149, 0.4542, 0.1620
#     measured): each within 0.01 (a cell is 0.0078; with the field's force made negligible,
#     -mhd_mu0 1e4, both are round: 0.279 and 0.443 both ways);
#   - magnetised_kh.opts (beta 1000) and with -mkh_beta 10, to t = 1: beta 1000 grows at 3.10 over
#     [0.5, 1] to M(1) = 0.0459 (python3 -m spmhd.kelvin_helmholtz), within 5%, E_mag +5.4% (within
#     [4.5%, 6.5%]); beta 10 stays below 2.5e-3 for t >= 0.4 (2.32e-3) and E_mag changes by at most
#     1e-3 (2.9e-4 measured); the total energy with the cleaning's to 1e-5 in both (6.0e-6 and 1.3e-7);
#   - lattice_3d.opts: 61 neighbours within 2h at t = 0.05 (median of 400 particles);
#   - ryu_jones_2a.opts (nx 400) and -nx 800, 1600: the L1 difference between successive resolutions
#     of rho, B_y and v_y over x in [-0.24, 0.48] (every wave, clear of the open ends; 1000 points of
#     spmhd-render --profile x) falls from 400 -> 800 to 800 -> 1600, to at most 0.85 of it (0.70,
#     0.74 and 0.71 measured).
# Runtime about 2 min on 2 cores.
set -u -o pipefail
B=$1; S=$2; PY=${3:-python3}
BIN=$B/bin/spmhd
NAME=shipped; source "$(dirname "$0")/helpers.sh"
export PYTHONPATH=$S/python${PYTHONPATH:+:$PYTHONPATH}
# current loop
run $MPI -n 2 $BIN -options_file $S/options/current_loop.opts -output_dir $W/loop -quiet
check "current_loop: |E_mag(2)/E_mag(0) - 0.9946|" $(absdiff $(awk -F, 'NR==2{e0=$6} END{print $6/e0}' $W/loop/diagnostics.csv) 0.9946) "<=" 1e-3
# MHD rotor
run $MPI -n 2 $BIN -options_file $S/options/mhd_rotor.opts -output_dir $W/rotor -quiet
run $PY $S/tests/cases/shipped_measures.py rotor $W/rotor
cat $W/log
check "mhd_rotor: |L/L0 - 0.3156|" $(absdiff $(awk -F': ' '/^angular momentum/{print $2}' $W/log) 0.3156) "<=" 0.02
check "mhd_rotor: |aspect - 1.622|" $(absdiff $(awk -F': ' '/^aspect/{print $2}' $W/log) 1.622) "<=" 0.05
# MHD blast
run $MPI -n 2 $BIN -options_file $S/options/mhd_blast.opts -output_dir $W/blast -quiet
run $PY $S/tests/cases/shipped_measures.py blast $W/blast
cat $W/log
for c in "cavity rho < 0.5 along B:0.30" "cavity rho < 0.5 across B:0.21" "hot region P > 0.5 along B:0.45" "hot region P > 0.5 across B:0.16"; do
  q=${c%:*}; want=${c##*:}
  check "mhd_blast: |$q - $want|" $(absdiff $(awk -F': ' -v q="$q" '$1==q{print $2}' $W/log) $want) "<=" 0.01
done
# magnetised Kelvin-Helmholtz, beta 1000 (as shipped) and 10
run $MPI -n 2 $BIN -options_file $S/options/magnetised_kh.opts -output_dir $W/mkh1000 -quiet
run $MPI -n 2 $BIN -options_file $S/options/magnetised_kh.opts -mkh_beta 10 -output_dir $W/mkh10 -quiet
run $PY -m spmhd.kelvin_helmholtz $W/mkh1000 -n 64
r=$(sed -n 's/^growth rate of M over \[0.5, 1\]: \([^ ]*\) .*/\1/p' $W/log); M1=$(sed -n 's/^  t = 1.0000  M = //p' $W/log)
check "magnetised_kh beta 1000: |rate over [0.5, 1] / 3.10 - 1|" $(absrel $r 3.10) "<=" 0.05
check "magnetised_kh beta 1000: |M(1) / 0.0459 - 1|" $(absrel $M1 0.0459) "<=" 0.05
run $PY -m spmhd.kelvin_helmholtz $W/mkh10 -n 64
check "magnetised_kh beta 10: largest M for t >= 0.4" $(awk '/^  t = /{if ($3 >= 0.4 && $6 > m) m = $6} END{print m}' $W/log) "<=" 2.5e-3
emag() { awk -F, 'NR==2{e0=$6} END{print $6/e0-1}' $1/diagnostics.csv; }
check "magnetised_kh beta 1000: E_mag(1)/E_mag(0) - 1" $(emag $W/mkh1000) ">=" 0.045
check "magnetised_kh beta 1000: E_mag(1)/E_mag(0) - 1" $(emag $W/mkh1000) "<=" 0.065
check "magnetised_kh beta 10: |E_mag(1)/E_mag(0) - 1|" $(emag $W/mkh10 | awk '{print $1<0?-$1:$1}') "<=" 1e-3
for b in 1000 10; do
  check "magnetised_kh beta $b: largest |E - E0|/E0 (with the cleaning's)" $(awk -F, 'NR==2{e0=$7+$13} NR>1{d=($7+$13)/e0-1; d=d<0?-d:d; if(d>m)m=d} END{print m}' $W/mkh$b/diagnostics.csv) "<=" 1e-5
done
# lattice (the throughput benchmark's case)
run $MPI -n 2 $BIN -options_file $S/options/lattice_3d.opts -output_dir $W/lattice -quiet
run $PY $S/tests/cases/shipped_measures.py lattice $W/lattice
cat $W/log
check "lattice_3d: median neighbours within 2h" $(awk -F': ' '/^median/{print $2}' $W/log) "==" 61
# Ryu-Jones 2A: self-convergence of the profiles
R=$B/bin/spmhd-render
for nx in 400 800 1600; do
  run $MPI -n 2 $BIN -options_file $S/options/ryu_jones_2a.opts -nx $nx -output_dir $W/rj$nx -quiet
  for f in rho By vy; do run $R $W/rj$nx --profile x -field $f -profile_npts 1000 -o $W/rj${nx}_$f.csv; done
done
l1() { paste -d, $W/rj$1_$3.csv $W/rj$2_$3.csv | awk -F, 'NR>1 && $1>=-0.24 && $1<=0.48 {d=$2-$4; s+=d<0?-d:d; n++} END{print s/n}'; }
for f in rho By vy; do
  a=$(l1 400 800 $f); b=$(l1 800 1600 $f)
  check "ryu_jones_2a: $f, L1(800 -> 1600) / L1(400 -> 800) ($b / $a)" $(awk -v a=$a -v b=$b 'BEGIN{print b/a}') "<=" 0.85
done
exit $fail
