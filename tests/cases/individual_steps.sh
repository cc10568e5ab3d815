#!/usr/bin/env bash
# Individual time steps (-ts_type leapfrog -ts_leapfrog_individual; ctest case.individual_steps):
# individual_steps.sh BUILD_DIR. The Sedov checks against the exact solution, against the
# global-step run and without the limiter are in sedov.sh (the shipped sedov.opts runs individual
# steps); this script checks:
#  - ranks: sedov.opts -nx 16 to t = 0.1 at -sph_cfl 0.12 (10 blocks, 108 substeps) on 1, 2 and 4
#    ranks: x, v, u, rho, h of the last snapshot agree to 1e-10 (measured 1e-15: no bin changed
#    with the rank count);
#  - restart: 3 blocks + restart from the third snapshot + 2 blocks equal 5 blocks to the last bit;
#  - MHD: the 3D magnetised blast (-setup mhd_blast -dim 3 -nx 24, 13 824 particles, Borve
#    subtraction, t = 0.05) with individual against global steps, for -mhd_cleaning constrained,
#    dedner and none: radial profiles of rho and |B| (40 bins to r = 0.5) differ by L1 / mean below
#    0.005, the mean h|div B|/|B| at t = 0.05 is within 1.2 times the global-step run's, and the total
#    energy changes by less than 1e-3. With cleaning, the one cleaning speed c_h bounds every
#    particle's step, so every particle shares one bin; without, they spread over bins 2-4 (2.4
#    times fewer particle evaluations). Measured: profiles 4.4e-4/4.7e-4 (constrained), 4.4e-4/4.6e-4
#    (dedner), 3.4e-4/4.2e-4 (none); div B ratio 0.98, 0.99, 1.05; energy 3.2e-4, 3.0e-4, 2.5e-4;
#  - the potential formulations (an inactive particle shows the B of its last evaluation): 2D
#    Orszag-Tang at nx 64 to t = 0.5, orszag_tang_vp.opts as shipped (vector potential, corrected
#    curl, alpha_B = 1; with individual steps the resistive heating takes Y of the difference curl,
#    an inactive neighbour having no fresh U of the corrected one) and the Euler potentials
#    (-mhd_ep_diss 1), individual against global steps: rho along y = 0.3125 differs by L1 / mean
#    0.0083 (vector potential; bound 0.03) and 0.0294 (Euler potentials; bound 0.06), the largest
#    energy change over the run 8.3e-3 and 7.7e-3 (global 8.6e-3 and 7.7e-3; bound 1.2e-2, that of
#    case.vp_orszag_tang), 1.47 and 1.43 times
#    fewer particle evaluations (at least 1.3); the vector potential at nx 32 on 1, 2 and 4 ranks
#    agrees to 1e-10 after 4 blocks (measured 2e-14; 3.7e-9 while a halo rebuilt after a density
#    pass, which some rank counts need and others not, still wrote its h into the h guess's
#    history), and 2 blocks + restart equal 4 blocks to the last bit;
#  - Sod (sod.opts, 1D with fixed boundary particles), -av_switch none and mm97: L1 errors of rho,
#    v and P against the exact solution at most 1.1 times the global leapfrog's;
#  - refusals: -ts_leapfrog_individual without -ts_type leapfrog, with -mhd_vp_force variational,
#    with -mhd_eta_implicit, with -av_switch cd10, and -ts_leapfrog_dt_max without
#    -ts_leapfrog_individual stop with one line naming the option.
. "$(dirname "$0")/common.sh"
CMP=$B/tests/snapcmp

# 1, 2 and 4 ranks: 108 substeps (10 blocks to t = 0.1 at -sph_cfl 0.12).
rk="-options_file $O/sedov.opts -nx 16 -t_final 0.1 -sph_cfl 0.12"
for n in 1 2 4; do run $MPI -n $n $BIN $rk -output_dir $W/r$n; done
check "substeps of the run" "$(sed -n 's/^individual time steps: \([0-9]*\) substeps.*/\1/p' $W/log)" ">=" 100
for n in 2 4; do
  $CMP diff $W/r1/snap_00010.h5 $W/r$n/snap_00010.h5 x,v,u,rho,h 1e-10 | sed "s/^/np=$n: /" || fail=1
done

# Restart from the snapshot at t = 0.03 (a synchronisation point of every bin).
run $MPI -n 2 $BIN -options_file $O/sedov.opts -nx 16 -output_dir $W/ra -quiet
run $MPI -n 2 $BIN -options_file $O/sedov.opts -nx 16 -t_final 0.03 -output_dir $W/rs -quiet
run $MPI -n 2 $BIN -options_file $O/sedov.opts -nx 16 -output_dir $W/rs -restart $W/rs/snap_00003.h5 -quiet
$CMP diff $W/ra/snap_00005.h5 $W/rs/snap_00005.h5 x,v,rho,h,u,restart/state,restart/aux,restart/rate 0 | sed "s/^/restart: /" || fail=1
# A global-step snapshot (no bin slots in its aux) restarted with individual steps: the run starts
# its bins afresh there and reaches t_final, its energy within the test's bound of the snapshot's.
run $BIN -options_file $O/sedov.opts -nx 12 -ts_leapfrog_individual 0 -t_final 0.02 -output_dir $W/gi -quiet
run $BIN -options_file $O/sedov.opts -nx 12 -t_final 0.03 -output_dir $W/gi -restart $W/gi -quiet
awk -F, 'NR == 2 { e0 = $4 + $5 } NR > 1 { t = $2; e = $4 + $5 } END { d = (e - e0) / e0; if (d < 0) d = -d;
         ok = t > 0.0299 && d < 2e-3; printf "%s global-step snapshot restarted with individual steps: t %.4g, energy change %.2e (bound 2e-3)\n", ok ? "ok  " : "FAIL", t, d; exit !ok }' \
  $W/gi/diagnostics.csv || fail=1

# The 3D magnetised blast, individual against global steps, with each cleaning of -mhd_cleaning.
for cl in constrained dedner none; do
  mb="-options_file $O/mhd_blast.opts -dim 3 -nx 24 -t_final 0.05 -output_dt 0.05 -ts_type leapfrog -mhd_cleaning $cl -quiet"
  run $MPI -n 2 $BIN $mb -output_dir $W/mg$cl
  run $MPI -n 2 $BIN $mb -ts_leapfrog_individual -output_dir $W/mi$cl
  sed -n 's/^particle steps per bin/['$cl'] particle steps per bin/p' $W/log
  for f in rho Bmag; do
    for d in mg$cl mi$cl; do run $R $W/$d --profile r -field $f -profile_npts 40 -profile_rmax 0.5 -o $W/$d/$f.csv; done
    check "MHD blast 3D [$cl]: L1($f individual - global) / mean" \
      "$(paste -d, $W/mg$cl/$f.csv $W/mi$cl/$f.csv | awk -F, 'NR>1 && $3>0 {a=$2-$5; s+=a<0?-a:a; m+=$2; n++} END{printf "%.5f", s/m}')" "<" 0.005
  done
  dg=$(awk -F, 'END{print $11}' $W/mg$cl/diagnostics.csv); di=$(awk -F, 'END{print $11}' $W/mi$cl/diagnostics.csv)
  check "MHD blast 3D [$cl]: mean h|div B|/|B| individual / global (global $dg)" "$(awk -v a=$di -v b=$dg 'BEGIN{print a/b}')" "<" 1.2
  check "MHD blast 3D [$cl]: |E(t) - E(0)| / E(0), individual" "$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; print d<0?-d:d}' $W/mi$cl/diagnostics.csv)" "<" 1e-3
done

# The potential formulations: Orszag-Tang (2D, nx 64) with options/orszag_tang_vp.opts as shipped
# and with the Euler potentials, individual against global steps: rho along y = 0.3125 at t = 0.5,
# L1 difference / mean; the largest total energy change over the run; fewer particle evaluations.
energy_max() { awk -F, 'NR==2{e=$7+$13} NR>1{d=($7+$13-e)/e; if(d<0)d=-d; if(d>m)m=d} END{printf "%.4e", m}' "$1/diagnostics.csv"; }
ep="-setup orszag_tang -t_final 0.5 -output_dt 0.1 -mhd_formulation euler_potentials -mhd_cleaning none -mhd_ep_diss 1 -ts_type leapfrog"
for f in vp ep; do
  if [ $f = vp ]; then base="-options_file $O/orszag_tang_vp.opts -nx 64"; cut=0.03; else base="$ep -nx 64"; cut=0.06; fi
  run $MPI -n 2 $BIN $base -output_dir $W/${f}g -quiet
  nglob=$(awk '/^run summary/{print $5 * 4096}' $W/log)
  run $MPI -n 2 $BIN $base -ts_leapfrog_individual -output_dir $W/${f}i
  nind=$(sed -n 's/.* blocks, \([0-9]*\) particle evaluations.*/\1/p' $W/log)
  sed -n 's/^particle steps per bin/['$f'] particle steps per bin/p' $W/log
  for d in ${f}g ${f}i; do run $R $(ls $W/$d/snap_*.h5 | tail -1) --profile x -field rho -centre 0.5,0.3125,0 -o $W/$d.csv; done
  check "Orszag-Tang [$f]: rho along y = 0.3125, L1(individual - global) / mean" \
    "$(paste -d, $W/${f}g.csv $W/${f}i.csv | awk -F, 'NR>1{d=$2-$4; a+=d<0?-d:d; m+=$2} END{printf "%.4f", a/m}')" "<" $cut
  check "Orszag-Tang [$f]: largest |E(t) - E(0)| / E(0), individual (global $(energy_max $W/${f}g))" "$(energy_max $W/${f}i)" "<" 1.2e-2
  check "Orszag-Tang [$f]: particle evaluations global / individual" "$(awk -v a=$nglob -v b=$nind 'BEGIN{print a/b}')" ">=" 1.3
done
# The vector potential on 1, 2 and 4 ranks (4 blocks to t = 0.2, halo rebuilds after a density pass
# on some rank counts only) and its restart from the snapshot at t = 0.1.
vr="-options_file $O/orszag_tang_vp.opts -nx 32 -t_final 0.2 -output_dt 0.05 -ts_leapfrog_individual -quiet"
for n in 1 2 4; do run $MPI -n $n $BIN $vr -output_dir $W/v$n; done
for n in 2 4; do
  $CMP diff $W/v1/snap_00004.h5 $W/v$n/snap_00004.h5 x,v,u,rho,h,B 1e-10 | sed "s/^/vector potential np=$n: /" || fail=1
done
run $MPI -n 2 $BIN $vr -t_final 0.1 -output_dir $W/vs
run $MPI -n 2 $BIN $vr -output_dir $W/vs -restart $W/vs/snap_00002.h5
$CMP diff $W/v2/snap_00004.h5 $W/vs/snap_00004.h5 x,v,rho,h,u,B,restart/state,restart/aux,restart/rate 0 | sed "s/^/vector potential restart: /" || fail=1

# Sod (1D, fixed boundary particles) with individual steps, -av_switch none and mm97 (alpha in the
# state): the L1 errors against the exact solution at most 1.1 times the global leapfrog's.
SODERR=$B/tests/sod_error
for sw in none mm97; do
  run $BIN -options_file $O/sod.opts -ts_type leapfrog -av_switch $sw -av_alpha_min 0.1 -output_dir $W/sg -quiet
  read -r _ _ _ _ _ rg vg pg _ < <($SODERR $W/sg/snap_00001.h5)
  run $BIN -options_file $O/sod.opts -ts_type leapfrog -ts_leapfrog_individual -av_switch $sw -av_alpha_min 0.1 -output_dir $W/si
  sed -n 's/^particle steps per bin/[sod '$sw'] particle steps per bin/p' $W/log
  read -r _ _ _ _ _ ri vi pi _ < <($SODERR $W/si/snap_00001.h5)
  for q in "rho $ri $rg" "v $vi $vg" "P $pi $pg"; do
    set -- $q
    check "Sod [$sw]: L1 $1 individual / global (global $3)" "$(awk -v a=$2 -v b=$3 'BEGIN{print a/b}')" "<=" 1.1
  done
done

# Refusals.
expect_error() { # expect_error PATTERN COMMAND...
  local pat=$1; shift
  if "$@" > $W/err 2>&1; then echo "FAIL exit 0: $*"; fail=1
  elif grep -q -- "$pat" $W/err; then echo "ok   refused: $pat"; else echo "FAIL no '$pat' in:"; cat $W/err; fail=1; fi
}
sed1="-setup sedov -nx 8 -t_final 0.001 -output_dir $W/x"
expect_error "-ts_leapfrog_individual needs -ts_type leapfrog" $BIN $sed1 -ts_leapfrog_individual
expect_error "-ts_leapfrog_dt_max and -ts_leapfrog_limiter need -ts_leapfrog_individual" $BIN $sed1 -ts_type leapfrog -ts_leapfrog_dt_max 0.01
expect_error "-ts_leapfrog_individual with -av_switch cd10" $BIN $sed1 -ts_type leapfrog -ts_leapfrog_individual -av_switch cd10
expect_error "-ts_leapfrog_individual with -mhd_vp_force variational or -mhd_vp_smooth" $BIN -setup orszag_tang -nx 16 -t_final 0.001 -output_dir $W/x \
  -ts_type leapfrog -ts_leapfrog_individual -mhd_formulation vector_potential -mhd_vp_force variational
expect_error "-ts_leapfrog_individual with -mhd_eta_implicit" $BIN -setup orszag_tang -nx 16 -t_final 0.001 -output_dir $W/x \
  -ts_type leapfrog -ts_leapfrog_individual -mhd_eta 0.01 -mhd_eta_implicit
exit $fail
