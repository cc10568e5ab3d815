#!/usr/bin/env bash
# Why the vector potential does not conserve energy with the Maxwell-stress force, and the force that does
# (-mhd_vp_force variational, mhd/potentials.cpp):   vp_energy.sh BUILD_DIR
# tests/energy_rate takes the rate of E_kin + E_int + E_mag along the RHS by central differences (-sph_htol 1e-12),
# Orszag-Tang -nx 32 with options/orszag_tang_vp.opts and the difference curl (-mhd_vp_curl difference) unless said,
# ideal (-mhd_ar none), 2 ranks:
#  - at t = 0.2 (shocks forming): |dE_tot/dt| / E_tot = 0.095 measured with the Maxwell stress (its work is not
#    -dE_mag/dx of B = curl A), bound > 5e-2; 1.0e-9 with the variational force, bound 1e-7;
#  - the 3D slab (-dim 3 -nx 16 -nz 8, t = 0.1) with v_z and A'_x, A'_y added (-er_perturb 0.05, a field and flow
#    that are not planar, so that A' moves and the term Y.(G + [B_ext x]) of the force acts): 6.7e-2 (Maxwell)
#    against 8.6e-9 (variational), same bounds;
#  - the variational force of the corrected curl (-mhd_vp_curl corrected, as shipped): 2.5e-9 (2D t = 0.2) and 2.9e-9
#    (3D, not planar), same bound; with -mhd_ar const 2.5e-9 and 2.8e-9, same bound;
#  - the heating of -mhd_ar const with the corrected curl (Maxwell stress) returns what the resistivity removes:
#    |dE_tot/dt with const - without| / |its dE_mag/dt| = 0 to print precision in 2D and 3D, bound 1e-6.
# Whole run to t = 0.5 with the variational force, -nx 32, -mhd_ar const as shipped: |E_tot(0.5)/E_tot(0) - 1|
# = 4.7e-4 (difference curl) and 1.8e-4 (corrected curl) measured (the leapfrog's error), bound 1e-3 (Maxwell stress:
# 2.4e-2). (Both are unstable here: E_mag(0.5) = 0.024 and 0.030 against 0.045 with the Maxwell stress;
# docs/vector_potential.md.)
# The options that the variational force cannot take are refused, naming them.
source "$(dirname "$0")/common.sh"
# dE_tot/dt along all of F over E_tot (energy_rate's lines "all ..." and "E_tot ...")
rel() { awk '$1=="all"{r=$6} $1=="E_tot"{e=$2} END{printf "%.3e", r/e}' $W/log; }
abs() { awk -v v=$1 'BEGIN{print v<0?-v:v}'; }

OT="-options_file $O/orszag_tang_vp.opts -nx 32 -quiet -mhd_vp_curl difference"
run $MPI -n 2 $BIN $OT -t_final 0.2 -output_dt 0.2 -output_dir $W/s2
OT3="$OT -dim 3 -nx 16 -nz 8"
run $MPI -n 2 $BIN $OT3 -t_final 0.1 -output_dt 0.1 -output_dir $W/s3
for c in "2D t = 0.2:$OT -restart $W/s2/snap_00001.h5" "3D t = 0.1, not planar:$OT3 -restart $W/s3/snap_00001.h5 -er_perturb 0.05"; do
  lab=${c%%:*}; o=${c#*:}
  run $MPI -n 2 $ER $o -mhd_ar none -sph_htol 1e-12 -er_eps 1e-5 -output_dir $W/er
  check "$lab: |dE_tot/dt| / E_tot, Maxwell stress" $(abs $(rel)) ">" 5e-2
  for c in difference corrected; do
    run $MPI -n 2 $ER $o -mhd_ar none -sph_htol 1e-12 -er_eps 1e-5 -mhd_vp_force variational -mhd_vp_curl $c -output_dir $W/er
    check "$lab: |dE_tot/dt| / E_tot, variational force, $c curl" $(abs $(rel)) "<" 1e-7
  done
  # with the artificial resistivity (-mhd_ar const) and the corrected curl: the variational force (U, V, G of
  # every neighbour), and the Maxwell stress, whose heating alone takes U (its first dim rows)
  run $MPI -n 2 $ER $o -mhd_ar const -sph_htol 1e-12 -er_eps 1e-5 -mhd_vp_force variational -mhd_vp_curl corrected -output_dir $W/er
  check "$lab: |dE_tot/dt| / E_tot, variational force, corrected curl, -mhd_ar const" $(abs $(rel)) "<" 1e-7
  run $MPI -n 2 $ER $o -mhd_ar const -sph_htol 1e-12 -er_eps 1e-5 -mhd_vp_curl corrected -output_dir $W/er
  read -r m1 t1 < <(awk '$1=="field"{m=$4} $1=="all"{t=$6} END{print m, t}' $W/log)
  run $MPI -n 2 $ER $o -mhd_ar none -sph_htol 1e-12 -er_eps 1e-5 -mhd_vp_curl corrected -output_dir $W/er
  read -r m0 t0 < <(awk '$1=="field"{m=$4} $1=="all"{t=$6} END{print m, t}' $W/log)
  check "$lab: corrected curl, |dE_tot/dt(const) - dE_tot/dt(none)| / |resistive dE_mag/dt|" \
    $(awk -v a=$t1 -v b=$t0 -v m=$m1 -v n=$m0 'BEGIN{d=a-b; r=m-n; printf "%.3e", (d<0?-d:d)/(r<0?-r:r)}') "<" 1e-6
done
for c in difference corrected; do
  run $MPI -n 2 $BIN $OT -output_dt 0.5 -mhd_vp_force variational -mhd_vp_curl $c -output_dir $W/v$c
  check "final time, variational force, $c curl" $(awk -F, 'END{print $2}' $W/v$c/diagnostics.csv) ">=" 0.49999
  check "|E_tot(0.5)/E_tot(0) - 1|, variational force, $c curl" \
    $(awk -F, 'NR==2{e=$7+$13} END{d=($7+$13-e)/e; printf "%.3e", d<0?-d:d}' $W/v$c/diagnostics.csv) "<" 1e-3
done

$BIN -help > $W/h 2>&1; grep -q -- "-mhd_vp_force" $W/h && echo "ok   -mhd_vp_force listed in -help" || { echo "FAIL -mhd_vp_force missing from -help"; fail=1; }
expect() { # expect TEXT options...: exits non-zero with TEXT in its message
  local text=$1; shift
  if $BIN "$@" -t_final 0 -output_dir $W/x > $W/o 2>&1; then echo "FAIL exit 0 for: $*"; fail=1; return; fi
  if grep -q -- "$text" $W/o; then echo "ok   '$*' -> $(grep -m1 -- "$text" $W/o)"; else echo "FAIL no '$text' in output of: $*"; cat $W/o; fail=1; fi
}
expect "mhd_vp_gauge none" $OT -mhd_vp_force variational -mhd_vp_gauge none
expect "mhd_divb_subtract" $OT -mhd_vp_force variational -mhd_divb_subtract
expect "mhd_vp_smooth" $OT -mhd_vp_force variational -mhd_vp_smooth
expect "mhd_vp_force and -mhd_vp_curl need" -options_file $O/orszag_tang.opts -mhd_vp_force variational
expect "mhd_vp_force" $OT -mhd_vp_force bogus
exit $fail
