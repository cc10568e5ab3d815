#!/usr/bin/env bash
# Case tests driven by ctest: cases.sh TEST BUILD_DIR. Each test asserts numbers (see each block).
set -u -o pipefail  # pipefail: a failing check piped into a prefixing filter still fails
T=$1; B=$2
BIN=$B/bin/spmhd; CMP=$B/tests/snapcmp; SODERR=$B/tests/sod_error
NAME=$T; source "$(dirname "$0")/helpers.sh"  # W, MPI, fail, check, run

case $T in
resist_decay)
  # Resistive decay of the rotating sine field (setup resistive_diffusion, periodic, v = 0):
  # B(t) = B(0) exp(-eta k^2 t). Relative L2 error of B at one e-folding (t = 1/(eta k^2)) below
  # 0.5% for explicit TS (RK4), TS ARKIMEX and ARKODE IMEX in 2D and 3D (nx 48 along the wave;
  # 1.9e-3 measured in 2D and 3D; the error is spatial, second order: 1.7e-2, 4.3e-3,
  # 1.1e-3 at nx 16, 32, 64).
  E=0.01; TE=$(awk -v e=$E 'BEGIN{k=8*atan2(1,1); printf "%.10g", 1/(e*k*k)}')
  C="-setup resistive_diffusion -nx 48 -ny 6 -mhd_eta $E -t_final $TE -quiet"
  # The vector potential (A = (B0/k)(0, sin kx, cos kx), eta Laplacian(A)) decays the same way,
  # explicitly and through the implicit substep (1.9e-3 measured); so does B with individual time
  # steps, each particle's bin from its own explicit diffusive limit (1.92e-3 measured).
  # In 3D the Wendland C2 kernel: on the cubic lattice the M4 spline lets rounding-level motions grow
  # (kinetic energy 1e-33 -> 1e-6 by t = 2.2, whatever eta), and the error at t_e then depended on
  # the summation order (3.5e-3 to 9.8e-3); Wendland C2 keeps the lattice (e_kin 5e-13 at t_e) and
  # gives 1.89e-3 for any summation order (Dehnen & Aly 2012 on the kernels' lattice stability).
  for o in "-dim 2" "-dim 2 -mhd_eta_implicit -ts_type arkimex" "-dim 2 -integrator arkode -arkode_mode imex" "-dim 3 -ny 4 -nz 4 -sph_kernel wendland_c2" \
           "-dim 2 -mhd_formulation vector_potential" "-dim 2 -mhd_formulation vector_potential -mhd_eta_implicit" \
           "-dim 2 -ts_type leapfrog -ts_leapfrog_individual"; do
    run $BIN $C $o -output_dir $W/d
    check "relative L2 error of B at one e-folding [$o]" $(awk '/B error against the exact/{print $NF}' $W/log) "<" 5e-3
  done
  # 3D with the implicit schemes at eta = 0.2 (step 10.6 times the explicit limit, 27 steps):
  # 1.8e-3 measured for TS ARKIMEX and ARKODE IMEX (explicit TS at eta 0.01 above: 3.5e-3).
  E=0.2; TE=$(awk -v e=$E 'BEGIN{k=8*atan2(1,1); printf "%.10g", 1/(e*k*k)}')
  for o in "-mhd_eta_implicit -ts_type arkimex" "-integrator arkode -arkode_mode imex -arkode_fixed_step"; do
    run $BIN -setup resistive_diffusion -dim 3 -nx 48 -ny 4 -nz 4 -mhd_eta $E -t_final $TE -quiet $o -output_dir $W/d3
    check "relative L2 error of B at one e-folding, 3D [$o]" $(awk '/B error against the exact/{print $NF}' $W/log) "<" 5e-3
  done
  ;;
resist_implicit)
  # Implicit Ohmic term with a time step 50 times the explicit diffusive limit (dt from the
  # Courant condition; the run prints the ratio): stable, error at one e-folding below 2%, for the
  # Crank-Nicolson substep, TS ARKIMEX, ARKODE IMEX (two ARK tables) and ARKODE implicit (SDIRK on the
  # whole RHS, Newton with the Ohmic Jacobian), fixed step; 1.1e-3 measured for ARKODE. Backward Euler is stable but
  # first order (5% here), so it is held to stability only (error below 10%).
  E=0.8; TE=$(awk -v e=$E 'BEGIN{k=8*atan2(1,1); printf "%.10g", 1/(e*k*k)}')
  C="-setup resistive_diffusion -nx 64 -ny 8 -mhd_eta $E -t_final $TE -quiet"
  while read -r tol o; do
    run $BIN $C $o -output_dir $W/i
    check "step / explicit limit [$o]" $(awk '/times the limit/{gsub(/\(/,""); print $(NF-3)}' $W/log) ">=" 50
    check "relative L2 error of B [$o]" $(awk '/B error against the exact/{print $NF}' $W/log) "<" $tol
  done <<'TABLE'
2e-2 -mhd_eta_implicit
2e-2 -mhd_eta_implicit -ts_type arkimex
2e-2 -integrator arkode -arkode_mode imex -arkode_fixed_step
2e-2 -integrator arkode -arkode_mode imex -arkode_imex_table ark436l2sa -arkode_fixed_step
2e-2 -integrator arkode -arkode_mode implicit -arkode_fixed_step
2e-2 -mhd_eta_implicit -mhd_formulation vector_potential
1e-1 -mhd_eta_implicit -mhd_eta_split be
TABLE
  ;;
resist_energy)
  # Magnetic energy lost equals the Ohmic heat gained: |dE_mag + dE_int + dE_kin| / |dE_mag| below
  # 1e-6 for the explicit term (fine steps; 1.2e-12 measured) and for the implicit substeps, whose
  # heating is built to balance exactly (2e-14 CN, 7e-14 BE measured); also with b_over_rho and
  # with the vector potential's implicit substep (7e-12 measured).
  C="-setup resistive_diffusion -nx 32 -ny 8 -quiet"
  for o in "-mhd_eta 0.01 -t_final 0.5" "-mhd_eta 0.01 -t_final 0.5 -mhd_induction b_over_rho" "-mhd_eta 0.8 -t_final 0.02 -mhd_eta_implicit" \
           "-mhd_eta 0.8 -t_final 0.02 -mhd_eta_implicit -mhd_eta_split be" "-mhd_eta 0.8 -t_final 0.02 -mhd_eta_implicit -mhd_formulation vector_potential"; do
    run $BIN $C $o -output_dir $W/e
    check "|dEmag + dEint + dEkin| / |dEmag| [$o]" $(awk -F, 'NR==2{m=$6;u=$5;k=$4} END{dm=$6-m; r=(dm+($5-u)+($4-k))/dm; print r<0?-r:r}' $W/e/diagnostics.csv) "<" 1e-6
    check "magnetic energy lost [$o]" $(awk -F, 'NR==2{m=$6} END{print (m-$6)/m}' $W/e/diagnostics.csv) ">" 0.05
  done
  ;;
resist_ts_arkode)
  # TS and ARKODE integrate the same case to the same B: TS RK4 at the Courant step against ARKODE
  # ERK, and TS ARKIMEX against ARKODE IMEX, at tight ARKODE tolerances: max |B_TS - B_ARKODE| /
  # max |B| below 1e-6.
  C="-setup resistive_diffusion -nx 32 -ny 8 -mhd_eta 0.01 -t_final 0.5 -quiet"
  run $BIN $C -output_dir $W/ts
  run $BIN $C -integrator arkode -arkode_mode explicit -arkode_rtol 1e-10 -arkode_atol 1e-12 -output_dir $W/ark
  $CMP diff $W/ts/snap_00001.h5 $W/ark/snap_00001.h5 B 1e-6 | sed 's/^/TS rk4 vs ARKODE ERK: /' || fail=1
  run $BIN $C -mhd_eta_implicit -ts_type arkimex -output_dir $W/ts2
  run $BIN $C -integrator arkode -arkode_mode imex -arkode_rtol 1e-10 -arkode_atol 1e-12 -output_dir $W/ark2
  $CMP diff $W/ts2/snap_00001.h5 $W/ark2/snap_00001.h5 B 1e-6 | sed 's/^/TS ARKIMEX vs ARKODE IMEX: /' || fail=1
  ;;
resist_ranks)
  # The implicit solve on 1 and 2 ranks (and 4 for the substep) gives the same B to 1e-8 relative:
  # Crank-Nicolson substep, TS ARKIMEX and ARKODE IMEX (KSP rtol 1e-10).
  C="-setup resistive_diffusion -nx 32 -ny 16 -mhd_eta 0.8 -t_final 0.03 -quiet"
  for o in "-mhd_eta_implicit" "-mhd_eta_implicit -ts_type arkimex" "-integrator arkode -arkode_mode imex -arkode_fixed_step"; do
    for n in 1 2 4; do
      [ $n = 4 ] && [ "$o" != "-mhd_eta_implicit" ] && continue
      run $MPI -n $n $BIN $C $o -output_dir $W/r$n
    done
    for n in 2 4; do
      [ -f $W/r$n/snap_00001.h5 ] || continue
      $CMP diff $W/r1/snap_00001.h5 $W/r$n/snap_00001.h5 B,u 1e-8 | sed "s/^/[$o] np=$n: /" || fail=1
    done
    rm -rf $W/r1 $W/r2 $W/r4
  done
  ;;
resist_bad_ksp)
  # A KSP that cannot converge (one iteration, rtol 1e-14) is a clear, non-zero-exit error naming the
  # -resist_ options, on the substep, TS ARKIMEX and ARKODE paths.
  C="-setup resistive_diffusion -nx 32 -ny 8 -mhd_eta 0.8 -t_final 0.01 -resist_ksp_max_it 1 -resist_ksp_rtol 1e-14 -quiet"
  for o in "-mhd_eta_implicit" "-mhd_eta_implicit -ts_type arkimex" "-integrator arkode -arkode_mode imex"; do
    if $BIN $C $o -output_dir $W/b > $W/o 2>&1; then echo "FAIL exit 0 for [$o]"; fail=1
    elif grep -q "implicit resistive solve diverged.*-resist_ksp_" $W/o; then echo "ok   [$o] -> $(grep -m1 'diverged' $W/o)"
    else echo "FAIL [$o] message:"; cat $W/o; fail=1; fi
  done
  ;;
resist_options)
  # Every resistivity and ARKODE option and value is in -help; bad values exit non-zero naming the option.
  $BIN -help > $W/h 2>&1 || { echo "FAIL -help exit status"; fail=1; }
  for o in -mhd_eta -mhd_eta_cfl -mhd_eta_implicit -mhd_eta_split -integrator arkode -arkode_mode -arkode_erk_table \
           -arkode_dirk_table -arkode_imex_table -arkode_rtol -arkode_atol -arkode_fixed_step -arkode_linear -diffusion_k \
           -diffusion_B0 -diffusion_P ark436l2sa implicit; do
    grep -q -- "$o" $W/h && echo "ok   $o listed" || { echo "FAIL $o missing from -help"; fail=1; }
  done
  # -log_view has a stage for each main phase, the implicit solve included.
  run $BIN -setup resistive_diffusion -nx 16 -ny 4 -mhd_eta 0.5 -t_final 0.002 -mhd_eta_implicit -log_view -output_dir $W/lv -quiet
  for st in "SPMHD neighbours" "SPMHD density" "SPMHD force" "SPMHD I/O" "SPMHD implicit" "SPMHD steps"; do
    grep -q "[0-9]: *$st:" $W/log && echo "ok   -log_view stage $st" || { echo "FAIL -log_view lacks stage $st"; fail=1; }
  done
  C="-setup resistive_diffusion -nx 16 -t_final 0"
  for o in "-mhd_eta -1" "-mhd_eta_cfl 0" "-mhd_eta_split bogus" "-integrator bogus" "-integrator arkode -arkode_mode bogus" \
           "-integrator arkode -arkode_erk_table BOGUS" "-integrator arkode -arkode_mode implicit -arkode_dirk_table BOGUS" \
           "-integrator arkode -arkode_imex_table bogus" "-integrator arkode -arkode_rtol 0" "-diffusion_k -1"; do
    set -- $o
    n=$(($# - 1)); eval "name=\${$n}"
    if $BIN $C $o -output_dir $W/x > $W/o 2>&1; then
      echo "FAIL exit 0 for $o"; fail=1
    elif grep -q -- "${name#-}" $W/o; then echo "ok   $o -> $(grep -m1 -- "${name#-}" $W/o)"; else echo "FAIL message lacks $name"; cat $W/o; fail=1; fi
  done
  ;;
lattice_density)
  # Periodic uniform lattices: SPH density equals the lattice value to 1e-3 for every kernel.
  # The lattice error depends on hfact alone (not on N); at the default hfact M4 on fcc and the
  # Wendland kernels carry the known positive density bias of Wendland functions (Dehnen & Aly
  # 2012, MNRAS 425, 1068, sec. 4): those rows use the larger hfact given, and the default-hfact
  # Wendland rows are held to 1.2e-2.
  while read -r k d lt hf tol; do
    nx=12; [ "$d" = 2 ] && nx=32
    opt=""; [ "$hf" != "-" ] && opt="-sph_hfact $hf"
    run $BIN -setup lattice -dim $d -nx $nx -lattice_type $lt -sph_kernel $k $opt -t_final 0 -output_dir $W/l -quiet
    grep -q "h iteration" $W/log && { echo "FAIL h iteration for $k"; fail=1; }
    $CMP const $W/l/snap_00000.h5 rho 1 $tol | sed "s/^/$k dim=$d $lt hfact=$hf: /" || fail=1
  done <<'TABLE'
m4 2 cubic - 1e-3
m4 2 close_packed - 1e-3
m4 3 cubic - 1e-3
m4 3 close_packed 1.25 1e-3
m5 2 cubic - 1e-3
m5 2 close_packed - 1e-3
m5 3 cubic - 1e-3
m5 3 close_packed - 1e-3
m6 2 cubic - 1e-3
m6 2 close_packed - 1e-3
m6 3 cubic - 1e-3
m6 3 close_packed - 1e-3
gaussian 2 cubic - 1e-3
gaussian 2 close_packed - 1e-3
gaussian 3 cubic - 1e-3
gaussian 3 close_packed - 1e-3
wendland_c2 2 cubic 2.4 1e-3
wendland_c2 2 close_packed 2.4 1e-3
wendland_c2 3 cubic 2.4 1e-3
wendland_c2 3 close_packed 2.4 1e-3
wendland_c4 2 cubic 2.0 1e-3
wendland_c4 3 close_packed 2.0 1e-3
wendland_c6 2 close_packed 2.0 1e-3
wendland_c6 3 cubic 2.0 1e-3
wendland_c2 3 cubic - 1.2e-2
wendland_c4 2 close_packed - 1.2e-2
wendland_c6 3 close_packed - 1.2e-2
TABLE
  ;;
ranks)
  # The same particles on 1, 2 and 4 ranks: density, h and the full RHS (restart/rate) agree to
  # 1e-12 relative (halo, periodic images and boundary particles correct).
  for c in "-setup lattice -dim 3 -nx 12 -lattice_noise 0.2 -lattice_vnoise 0.3" \
           "-setup lattice -dim 2 -nx 40 -lattice_type close_packed -lattice_noise 0.2 -lattice_vnoise 0.3 -sph_kernel wendland_c4" \
           "-setup sod -dim 1 -nx 200" "-setup sod -dim 3 -nx 48 -ny 6" \
           "-setup kelvin_helmholtz -nx 48 -av_switch mm97"; do
    for n in 1 2 4; do run $MPI -n $n $BIN $c -t_final 0 -output_dir $W/r$n -quiet; done
    for n in 2 4; do
      $CMP diff $W/r1/snap_00000.h5 $W/r$n/snap_00000.h5 rho,h,restart/rate 1e-12 | sed "s/^/[$c] np=$n: /" || fail=1
    done
  done
  ;;
sod)
  # Sod shock tube vs the exact Riemann solution at t = 0.2: L1 errors below thresholds set from
  # the convergence study (bench/README.md) and observed order >= 0.8 from nx = 200 to 800.
  declare -A E
  for nx in 200 400 800; do
    run $BIN -options_file $(dirname $0)/../../options/sod.opts -nx $nx -output_dir $W/s$nx -quiet
    read -r _ _ _ _ _ r v p u < <($SODERR $W/s$nx/snap_00001.h5)
    E[$nx,rho]=$r; E[$nx,v]=$v; E[$nx,P]=$p
  done
  check "L1 rho nx=200" ${E[200,rho]} "<" 1.2e-2; check "L1 v nx=200" ${E[200,v]} "<" 3.5e-2; check "L1 P nx=200" ${E[200,P]} "<" 1.2e-2
  check "L1 rho nx=400" ${E[400,rho]} "<" 7e-3;   check "L1 v nx=400" ${E[400,v]} "<" 2.2e-2; check "L1 P nx=400" ${E[400,P]} "<" 6.5e-3
  check "L1 rho nx=800" ${E[800,rho]} "<" 4e-3;   check "L1 v nx=800" ${E[800,v]} "<" 9e-3;   check "L1 P nx=800" ${E[800,P]} "<" 3.5e-3
  for f in rho v P; do
    o=$(awk -v a=${E[200,$f]} -v b=${E[800,$f]} 'BEGIN{print log(a/b)/log(4)}')
    check "order $f" $o ">=" 0.8
  done
  ;;
sod_switches)
  # Every -av_switch and the 3D slab variant reach the same Sod accuracy.
  for sw in none mm97 cd10; do
    run $BIN -options_file $(dirname $0)/../../options/sod.opts -nx 400 -av_switch $sw -av_alpha_min 0.1 -output_dir $W/sw -quiet
    read -r _ _ _ _ _ r v p u < <($SODERR $W/sw/snap_00001.h5)
    check "L1 rho av_switch=$sw" $r "<" 6e-3; check "L1 v av_switch=$sw" $v "<" 2e-2
  done
  run $MPI -n 2 $BIN -options_file $(dirname $0)/../../options/sod_3d.opts -output_dir $W/s3 -quiet
  read -r _ _ _ _ _ r v p u < <($SODERR $W/s3/snap_00001.h5)
  # coarse slab (right-state spacing 1/64): measured L1 rho 3.6e-2, P 4.2e-2
  check "L1 rho 3D slab" $r "<" 4.5e-2; check "L1 P 3D slab" $p "<" 5e-2
  ;;
conservation)
  # Periodic KH box: total momentum conserved to 1e-12 relative (to sum m|v| ~ sqrt(2 M E_kin))
  # over 100 steps for every explicit TS type; total energy error below 1e-3 with rk4 at the
  # default CFL (to t = 0.3) and leapfrog.
  for ts in "-ts_type rk -ts_rk_type 4" "-ts_type rk -ts_rk_type 2a" "-ts_type rk -ts_rk_type 3" "-ts_type ssp" "-ts_type euler" "-ts_type leapfrog"; do
    run $MPI -n 2 $BIN -setup kelvin_helmholtz -nx 32 $ts -max_steps 100 -t_final 10 -output_dir $W/c -quiet
    dp=$(awk -F, 'NR==2{px=$8;py=$9;e=$4} END{d=sqrt(($8-px)^2+($9-py)^2); print d/sqrt(2*e)}' $W/c/diagnostics.csv)
    check "momentum drift [$ts]" $dp "<" 1e-12
  done
  for ts in "-ts_type rk -ts_rk_type 4" "-ts_type leapfrog"; do
    run $MPI -n 2 $BIN -setup kelvin_helmholtz -nx 32 $ts -t_final 0.3 -output_dir $W/e -quiet
    de=$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; if(d<0)d=-d; print d}' $W/e/diagnostics.csv)
    check "energy error [$ts]" $de "<" 1e-3
  done
  ;;
restart)
  # 20 steps equal 10 steps + restart + 10 steps to the last bit (rk4 and leapfrog, 2 ranks). A stop
  # snapshot takes the name of the next regular one, which the continued run overwrites.
  for ts in "-ts_type rk" "-ts_type leapfrog" "-ts_type rk -av_switch cd10"; do
    base="-setup kelvin_helmholtz -nx 32 $ts -t_final 10 -quiet"
    run $MPI -n 2 $BIN $base -max_steps 20 -output_dir $W/a
    run $MPI -n 2 $BIN $base -max_steps 10 -output_dir $W/b
    run $MPI -n 2 $BIN $base -max_steps 10 -output_dir $W/b -restart $W/b/snap_00001.h5
    $CMP diff $W/a/snap_00001.h5 $W/b/snap_00001.h5 x,v,rho,h,u,restart/state,restart/aux,restart/rate 0 | sed "s/^/[$ts] /" || fail=1
  done
  ;;
bad_input)
  # Bad input: non-zero exit within 30 s and one line "spmhd: error: ..." naming the option or file.
  expect() { # expect TEXT command...
    local text=$1; shift
    timeout 30 "$@" > $W/o 2>&1; local rc=$?
    if [ $rc = 0 ]; then echo "FAIL exit 0 for: $*"; fail=1; return; fi
    if [ $rc = 124 ]; then echo "FAIL no exit within 30 s: $*"; fail=1; return; fi
    if grep -q "Sanitizer\|runtime error:" $W/o; then echo "FAIL sanitizer report for: $*"; cat $W/o; fail=1; return; fi
    # (each rank of a collective error prints the same line)
    if [ "$(grep '^spmhd: error:' $W/o | sort -u | wc -l)" != 1 ]; then echo "FAIL not one error line for: $*"; cat $W/o; fail=1; return; fi
    if grep '^spmhd: error:' $W/o | grep -q -- "$text"; then echo "ok   '$*' -> $(grep -m1 '^spmhd: error:' $W/o)"; else echo "FAIL no '$text' in the error line of: $*"; cat $W/o; fail=1; fi
  }
  expect "sph_kernel" $BIN -setup lattice -dim 2 -sph_kernel nonsense -output_dir $W/x
  expect "sph_hfact" $BIN -setup lattice -dim 2 -sph_hfact -1 -output_dir $W/x
  expect "nx" $BIN -setup lattice -dim 2 -nx 0 -output_dir $W/x
  expect "nx" $BIN -setup sod -nx 0 -output_dir $W/x
  expect "av_switch" $BIN -setup sod -av_switch bogus -output_dir $W/x
  expect "setup" $BIN -setup nosuchcase -output_dir $W/x
  expect "$W/missing.h5" $BIN -setup sod -restart $W/missing.h5 -output_dir $W/x
  head -c 4096 /dev/urandom > $W/corrupt.h5
  expect "$W/corrupt.h5" $BIN -setup sod -restart $W/corrupt.h5 -output_dir $W/x
  # A snapshot cut short (what a kill during a write left before snapshots were renamed when complete).
  run $BIN -setup sod -nx 50 -t_final 0 -output_dir $W/t -quiet
  head -c 20000 $W/t/snap_00000.h5 > $W/trunc.h5
  expect "$W/trunc.h5" $BIN -setup sod -nx 50 -restart $W/trunc.h5 -output_dir $W/x
  expect "output_dir: cannot create directory /proc/spmhd" $BIN -setup sod -nx 50 -output_dir /proc/spmhd
  # A snapshot that cannot take its name (a directory holds it): completed in the background, the
  # run stops at the next snapshot naming it, on every rank, and snapshot 0 stays complete.
  mkdir -p $W/blocked/snap_00001.h5/x
  expect "Cannot complete snapshot $W/blocked/snap_00001.h5" $MPI -n 2 $BIN -setup sod -nx 50 -t_final 0.02 -output_dt 0.005 -output_dir $W/blocked
  [ -f $W/blocked/snap_00000.h5 ] && [ ! -e $W/blocked/snap_00001.h5.tmp ] || { echo "FAIL snapshot 0 missing or snapshot 1's temporary file left"; ls $W/blocked; fail=1; }
  # Options that no component reads: an error naming the option and the nearest known one.
  printf -- '-setup sod\n-mhd_cleanign dedner\n' > $W/typo.opts
  expect "mhd_cleanign.*nearest known option: -mhd_cleaning" $BIN -options_file $W/typo.opts -output_dir $W/x
  expect "sph_kernal.*nearest known option: -sph_kernel" $BIN -setup sod -sph_kernal m6 -output_dir $W/x
  expect "ts_rk_typ.*nearest known option: -ts_rk_type" $BIN -setup sod -ts_rk_typ 3 -output_dir $W/x
  expect "nz is not read in this configuration" $BIN -setup sod -nz 4 -output_dir $W/x
  expect "lf_nx" $MPI -n 2 $BIN -setup sod -lf_nx 4 -output_dir $W/x
  # ... which -options_allow_unused turns into a warning (the run goes on and exits 0).
  $BIN -setup sod -nx 50 -t_final 0.001 -mhd_cleanign dedner -options_allow_unused -output_dir $W/w -quiet > $W/o 2>&1 \
    && grep -q "warning: unused option: -mhd_cleanign" $W/o && echo "ok   -options_allow_unused: warning, exit 0" \
    || { echo "FAIL -options_allow_unused"; cat $W/o; fail=1; }
  # Options that PETSc reads at start-up, at the end or at the first solve are not reported.
  run $BIN -setup sod -nx 50 -t_final 0.001 -log_view :$W/lv.txt -malloc_debug -ts_view -options_left 0 -ksp_view -output_dir $W/w -quiet
  echo "ok   -log_view -malloc_debug -ts_view -options_left -ksp_view accepted"
  # TSSolve options that the step loop would override are refused with the spmhd option to use.
  expect "ts_max_steps.*-max_steps" $BIN -setup sod -ts_max_steps 5 -output_dir $W/x
  expect "ts_max_time.*-t_final" $BIN -setup sod -ts_max_time 0.1 -output_dir $W/x
  expect "ts_dt" $BIN -setup sod -ts_dt 1e-4 -output_dir $W/x
  expect "ts_monitor" $BIN -setup sod -ts_monitor -output_dir $W/x
  expect "ts_adapt_type is not applied.*sph_cfl" $BIN -setup sod -ts_adapt_type basic -output_dir $W/x
  expect "ts_rk_multirate is not applied" $BIN -setup sod -ts_rk_multirate -output_dir $W/x
  # Options of a scheme the run does not have are refused, not ignored (the run would be the same).
  expect "mhd_cleaning has no effect: this run has no magnetic field" $BIN -setup sod -mhd_cleaning dedner -output_dir $W/x
  expect "mhd_formulation has no effect: this run has no magnetic field" $BIN -setup sod -mhd_formulation vector_potential -output_dir $W/x
  expect "eos_cs has no effect with -eos_type adiabatic" $BIN -setup sod -eos_cs 2 -output_dir $W/x
  expect "eos_gamma has no effect with -eos_type isothermal" $BIN -setup sod -eos_type isothermal -eos_gamma 1.4 -output_dir $W/x
  expect "mhd_eta_implicit has no effect without an Ohmic term" $BIN -setup orszag_tang -nx 16 -mhd_eta_implicit -output_dir $W/x
  expect "arkode_mode imex needs an Ohmic term" $BIN -setup sod -integrator arkode -arkode_mode imex -output_dir $W/x
  expect "arkode_mode implicit needs an Ohmic term" $MPI -n 2 $BIN -setup orszag_tang -nx 16 -integrator arkode -arkode_mode implicit -output_dir $W/x
  expect "arkode_dirk_table has no effect with -arkode_mode explicit" $BIN -setup sod -integrator arkode -arkode_dirk_table ARKODE_SDIRK_5_3_4 -output_dir $W/x
  expect "arkode_imex_table has no effect with -arkode_mode explicit" $BIN -setup sod -integrator arkode -arkode_imex_table ark436l2sa -output_dir $W/x
  expect "arkode_linear has no effect with -arkode_mode explicit" $BIN -setup sod -integrator arkode -arkode_linear 0 -output_dir $W/x
  expect "arkode_rtol and -arkode_atol have no effect with -arkode_fixed_step" $BIN -setup sod -integrator arkode -arkode_fixed_step -arkode_rtol 1e-6 -output_dir $W/x
  # Implicit TS types (they would need a Jacobian of the SPH RHS) are refused with the list that works.
  for t in beuler cn theta bdf rosw; do
    expect "ts_type $t.*euler, rk, ssp, leapfrog" $BIN -setup sod -ts_type $t -output_dir $W/x
  done
  expect "ts_type arkimex.*mhd_eta_implicit" $BIN -setup sod -ts_type arkimex -output_dir $W/x
  expect "ts_type has no effect with -integrator arkode" $BIN -setup sod -integrator arkode -ts_type rk -output_dir $W/x
  # Resource guard: the particle count and its memory estimate before anything is allocated.
  expect "nx, -ny, -nz: 1e+15 particles need about .* more than the memory available" $BIN -setup lattice -dim 3 -nx 100000 -output_dir $W/x
  expect "nx, -ny, -nz: the particle count overflows 64-bit" $BIN -setup lattice -dim 3 -nx 3000000 -output_dir $W/x
  expect "nx: .* particles need about .* more than the memory available" $BIN -setup sod -nx 2000000000 -output_dir $W/x
  expect "nx: .* particles need about .* more than the memory available" $BIN -setup mhd_rotor -nx 2000000 -output_dir $W/x
  # 2.6e5 particles: 386 MiB estimated (the run's peak RSS is about 300 MB)
  expect "particles need about 386 MiB, more than the -max_memory limit of 102 MiB" $BIN -setup lattice -dim 3 -nx 64 -max_memory 0.1 -output_dir $W/x
  expect "exceed PETSc's 32-bit index range" $BIN -setup lattice -dim 3 -nx 700 -max_memory 1e5 -output_dir $W/x
  expect "max_memory must be >= 0" $BIN -setup sod -max_memory -1 -output_dir $W/x
  expect "malloc_mmap_threshold must be in \\[0, 1024\\] MiB" $BIN -setup sod -malloc_mmap_threshold -1 -output_dir $W/x
  # The allocator setting changes where arrays live (here the 1.4 MiB arrays), not a digit of the results.
  for m in 0 1; do run $BIN -setup lattice -dim 3 -nx 24 -max_steps 5 -output_dt 0 -output_dir $W/m$m -quiet -malloc_mmap_threshold $m; done
  cmp -s $W/m0/diagnostics.csv $W/m1/diagnostics.csv && echo "ok   diagnostics equal with -malloc_mmap_threshold 0 and 1" ||
    { echo "FAIL diagnostics differ with -malloc_mmap_threshold 0 and 1"; fail=1; }
  ;;
snapshot_kill)
  # Atomic snapshots: SIGKILL while a snapshot is being written (its temporary snap_NNNNN.h5.tmp
  # exists) leaves only complete snap_*.h5 files, and each of them restarts. 2D lattice of 65536
  # particles, 16 MB per snapshot, one per step; on 1 rank and on 2 (both ranks killed). Before the
  # temporary name the same kill left a truncated snap_00003.h5 (14.7 of 16.3 MB, "not an HDF5 file").
  L="-setup lattice -dim 2 -nx 256"
  for n in 1 2; do
    D=$W/k$n; rm -rf $D
    if [ $n = 1 ]; then $BIN $L -t_final 1 -output_dt 1e-7 -output_dir $D -quiet > $W/log$n 2>&1 & pid=$!
    else $MPI -n 2 $BIN $L -t_final 1 -output_dt 1e-7 -output_dir $D -quiet > $W/log$n 2>&1 & pid=$!; fi
    # wait (at most 60 s) for a temporary of the third snapshot or later, then kill every process of the run
    for i in $(seq 30000); do
      tmp=$(ls $D/snap_0000[2-9].h5.tmp 2>/dev/null | head -1); [ -n "$tmp" ] && break; sleep 0.002
    done
    if [ $n = 1 ]; then kill -9 $pid; else pkill -9 -P $pid spmhd; kill -9 $pid; fi
    wait $pid 2>/dev/null
    if [ -n "$tmp" ]; then echo "ok   np=$n killed while writing $(basename $tmp)"; else echo "FAIL np=$n: no snapshot write seen in 60 s"; cat $W/log$n; fail=1; continue; fi
    nsnap=0
    for f in $D/snap_*.h5; do
      if $BIN $L -restart $f -max_steps 1 -t_final 1 -output_dir $W/r -quiet > $W/o 2>&1; then nsnap=$((nsnap + 1))
      else echo "FAIL np=$n: $(basename $f) does not restart:"; cat $W/o; fail=1; fi
    done
    check "np=$n snapshots left that open and restart" $nsnap ">=" 2
  done
  ;;
smoke)
  # A few steps of every kernel, integrator, formulation and resistive scheme, 3D, 2 ranks and the
  # renderer: a fast pass over the code paths (the sanitizer subset, scripts/test.sh --sanitize).
  # Each run's total-energy drift |E(end) - E(0)|/E(0) from diagnostics.csv stays below its bound;
  # the largest measured is given per group (release build).
  drift() { awk -F, 'NR==2{e=$7} END{d=($7-e)/e; print d<0?-d:d}' $1/diagnostics.csv; }
  drift_below() { # drift_below BOUND, one run per line of options on stdin: each run's drift < BOUND
    local o; while read -r o; do
      run $BIN $o -output_dir $W/s -quiet < /dev/null; check "energy drift [$o]" $(drift $W/s) "<" $1; rm -rf $W/s
    done
  }
  L="-setup lattice -dim 2 -nx 16 -lattice_vnoise 0.2 -lattice_B0 0.2 -max_steps 5"
  OT="-setup orszag_tang -nx 16 -max_steps 5"
  RD="-setup resistive_diffusion -dim 2 -nx 16 -ny 4 -mhd_eta 0.05 -max_steps 5"
  # bound 1e-5: conservative schemes (measured at most 3.8e-6, leapfrog; 2.0e-6 gaussian kernel)
  drift_below 1e-5 <<LIST
$L -sph_kernel m4
$L -sph_kernel m5
$L -sph_kernel m6
$L -sph_kernel wendland_c2
$L -sph_kernel wendland_c4
$L -sph_kernel wendland_c6
$L -sph_kernel gaussian
$L -ts_type ssp
$L -ts_type leapfrog
$L -integrator arkode
$L -av_switch mm97
$L -av_switch cd10
$OT -mhd_cleaning dedner
$OT -mhd_cleaning constrained -mhd_ar tp13
$RD
$RD -mhd_eta_implicit
$RD -mhd_eta_implicit -mhd_eta_split be
$RD -mhd_eta_implicit -ts_type arkimex
$RD -integrator arkode -arkode_mode imex
$RD -integrator arkode -arkode_mode implicit
$RD -mhd_formulation vector_potential -mhd_eta_implicit
-setup lattice -dim 3 -nx 8 -lattice_vnoise 0.2 -lattice_B0 0.2 -max_steps 3
-setup sod -nx 50 -max_steps 5
-setup sod -dim 3 -nx 16 -ny 4 -max_steps 3
-setup kelvin_helmholtz -nx 16 -max_steps 3
-setup mhd_rotor -nx 24 -max_steps 3
-setup current_loop -nx 16 -max_steps 3 -mhd_formulation vector_potential
LIST
  # bound 5e-3: first-order Euler (1.6e-3), the potentials (1.3e-3, not energy-conjugate)
  drift_below 5e-3 <<LIST
$L -ts_type euler
$OT -mhd_formulation vector_potential
$OT -mhd_formulation euler_potentials
LIST
  # B/rho with the B div B subtraction and smoothing (not conservative: 3.3e-2 measured)
  drift_below 0.1 <<< "$OT -mhd_induction b_over_rho -mhd_divb_subtract -mhd_smooth_every 2"
  # kinematic Roberts flow (energy not conserved): E_mag stays positive
  run $BIN -options_file $(dirname $0)/../../options/roberts_flow.opts -nx 6 -max_steps 3 -fit_growth_from -1 -diag_every 1 -output_dir $W/s -quiet
  check "Roberts flow E_mag after 3 steps" $(awk -F, 'END{print $6}' $W/s/diagnostics.csv) ">" 0; rm -rf $W/s
  # 2 ranks against 1 (Orszag-Tang, 5 steps; 3e-14 measured) and the renderer on the result
  run $BIN $OT -output_dir $W/r1 -quiet
  run $MPI -n 2 $BIN $OT -output_dir $W/r2 -quiet
  $CMP diff $W/r1/snap_00001.h5 $W/r2/snap_00001.h5 rho,B,u 1e-10 || fail=1
  run $B/bin/spmhd-render $W/r2/snap_00001.h5 -field rho -npix 64 -o $W/rho.png
  check "rendered PNG size (bytes)" $(stat -c %s $W/rho.png) ">" 1000
  ;;
help)
  # -help lists every option with its default and exits 0.
  $BIN -help > $W/h 2>&1 || { echo "FAIL -help exit status"; fail=1; }
  for o in -setup -dim -nx -ny -nz -t_final -output_dir -output_dt -restart -sph_kernel -sph_hfact -sph_htol -sph_cfl \
           -sph_cforce -eos_type -eos_gamma -av_switch -av_alpha -av_alpha_min -ac_alpha -ts_type -integrator -quiet \
           -lattice_type -kh_ramp -sod_rho_left -max_memory -malloc_mmap_threshold -options_allow_unused; do
    grep -q -- "$o" $W/h && echo "ok   $o listed" || { echo "FAIL $o missing from -help"; fail=1; }
  done
  for v in m4 m5 m6 wendland_c2 wendland_c4 wendland_c6 gaussian mm97 cd10 isothermal; do
    grep -q -- "$v" $W/h && echo "ok   value $v listed" || { echo "FAIL value $v missing from -help"; fail=1; }
  done
  ;;
mhd_derivs)
  # SPMHD operators on a periodic lattice with analytic sine B and v (tests/cases/mhd_derivs.cpp):
  # div B, curl B, the induction rate and the Lorentz force against the analytic values, second
  # order in the spacing; artificial resistivity removes magnetic energy.
  declare -A D
  for nx in 16 32 64; do
    run $BIN -setup lattice -dim 2 -nx $nx -lattice_B0 0.3 -lattice_v0 0.1 -av_alpha 0 -t_final 0 -output_dir $W/d$nx -quiet
    read -r _ _ _ _ _ a b c d < <($B/tests/mhd_derivs $W/d$nx/snap_00000.h5 0.3 0.1)
    D[$nx,divB]=$a; D[$nx,curlB]=$b; D[$nx,dBdt]=$c; D[$nx,accel]=$d
  done
  check "relL2 div B nx=32" ${D[32,divB]} "<" 1.5e-2; check "relL2 curl B nx=32" ${D[32,curlB]} "<" 1.5e-2
  check "relL2 dB/dt nx=32" ${D[32,dBdt]} "<" 1.5e-2; check "relL2 Lorentz accel nx=32" ${D[32,accel]} "<" 4e-2
  for f in divB curlB dBdt accel; do
    check "order $f" $(awk -v a=${D[16,$f]} -v b=${D[64,$f]} 'BEGIN{print log(a/b)/log(4)}') ">=" 1.8
  done
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -av_alpha 0 -mhd_ar const -t_final 0 -output_dir $W/ar -quiet
  read -r _ de _ rel < <($B/tests/mhd_derivs --ar $W/ar/snap_00000.h5 $W/d32/snap_00000.h5)
  check "AR magnetic energy rate" $de "<" 0; check "AR relative size" $(awk -v r=$rel 'BEGIN{print -r}') ">" 1e-3
  # 3D lattice too
  run $BIN -setup lattice -dim 3 -nx 24 -lattice_B0 0.3 -lattice_v0 0.1 -av_alpha 0 -t_final 0 -output_dir $W/d3 -quiet
  read -r _ _ _ _ _ a b c d < <($B/tests/mhd_derivs $W/d3/snap_00000.h5 0.3 0.1)
  check "3D relL2 div B" $a "<" 1.5e-2; check "3D relL2 dB/dt" $c "<" 1.5e-2; check "3D relL2 accel" $d "<" 5e-2
  ;;
mhd_energy)
  # Total energy (kinetic + internal + magnetic) conserved by the SPMHD discretisation: relative drift
  # over t = 0.05 below 1e-8 for ideal MHD in each formulation and resistivity switch; with
  # constrained cleaning and no damping (sigma 0) E + E_clean is conserved likewise, while Dedner
  # cleaning (not energy-conjugate) is not: the constrained scheme never adds energy.
  for o in "" "-mhd_ar const" "-mhd_ar tp13" "-mhd_induction b_over_rho"; do
    run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -t_final 0.05 $o -output_dir $W/e -quiet
    check "energy drift [$o]" $(awk -F, 'NR==2{e=$7} END{d=($7-e)/e; print d<0?-d:d}' $W/e/diagnostics.csv) "<" 1e-8
  done
  # leapfrog: second-order time error only (1.1e-5 measured at the default CFL)
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -t_final 0.05 -ts_type leapfrog -output_dir $W/e -quiet
  check "energy drift [leapfrog]" $(awk -F, 'NR==2{e=$7} END{d=($7-e)/e; print d<0?-d:d}' $W/e/diagnostics.csv) "<" 5e-5
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -t_final 0.05 -mhd_cleaning constrained -mhd_clean_sigma 0 -output_dir $W/c -quiet
  check "E+E_clean drift, constrained" $(awk -F, 'NR==2{e=$7+$13} END{d=($7+$13-e)/e; print d<0?-d:d}' $W/c/diagnostics.csv) "<" 1e-8
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -t_final 0.05 -mhd_cleaning constrained -output_dir $W/c2 -quiet
  check "E+E_clean never increases (constrained, sigma default)" $(awk -F, 'NR==2{p=$7+$13; mx=0} NR>2{d=$7+$13-p; if(d>mx)mx=d; p=$7+$13} END{print mx}' $W/c2/diagnostics.csv) "<=" 1e-12
  ;;
mhd_ranks)
  # Orszag-Tang initial RHS (forces, dB/dt, dpsi/dt in restart/rate; div B, alpha_B) on 1, 2, 4
  # ranks agree to 1e-12 relative; also a cubic 3D slab with Dedner cleaning and subtraction (on the
  # cubic lattice div B cancels alike on every rank count; on the close-packed one it is round-off, 1e-15).
  O=$(dirname $0)/../../options
  for c in "-options_file $O/orszag_tang.opts -nx 48" "-options_file $O/orszag_tang.opts -dim 3 -nx 24 -nz 6 -ot_close_packed 0 -mhd_cleaning dedner -mhd_divb_subtract -mhd_induction b_over_rho"; do
    for n in 1 2 4; do run $MPI -n $n $BIN $c -t_final 0 -output_dir $W/r$n -quiet; done
    for n in 2 4; do
      $CMP diff $W/r1/snap_00000.h5 $W/r$n/snap_00000.h5 rho,B,divB,restart/rate 1e-12 | awk -v p="[$c] np=$n: " '{print p $0}' || fail=1
    done
  done
  ;;
mhd_options)
  # Every MHD option and value is in -help; unknown values exit non-zero naming the option.
  $BIN -help > $W/h 2>&1 || { echo "FAIL -help exit status"; fail=1; }
  for o in -mhd -mhd_mu0 -mhd_induction -mhd_divb_subtract -mhd_divb_subtract_beta -mhd_cleaning -mhd_clean_ch_factor \
           -mhd_clean_sigma -mhd_smooth_every -mhd_ar -mhd_ar_alpha b_over_rho dedner constrained tp13; do
    grep -q -- "$o" $W/h && echo "ok   $o listed" || { echo "FAIL $o missing from -help"; fail=1; }
  done
  for o in "-mhd_cleaning bogus" "-mhd_ar bogus" "-mhd_induction bogus" "-mhd_mu0 -1" "-mhd_clean_ch_factor 0"; do
    set -- $o
    if $BIN -options_file $(dirname $0)/../../options/orszag_tang.opts $o -t_final 0 -output_dir $W/x > $W/o 2>&1; then
      echo "FAIL exit 0 for $o"; fail=1
    elif grep -q -- "${1#-}" $W/o; then echo "ok   $o -> $(head -1 $W/o)"; else echo "FAIL message lacks $1"; cat $W/o; fail=1; fi
  done
  ;;
orszag_tang)
  # Orszag-Tang vortex as shipped (options/orszag_tang.opts: leapfrog, constrained cleaning with
  # -mhd_clean_heat, tp13 resistivity) to t = 0.5 at nx = 96 on 2 ranks: total momentum conserved
  # to 1e-10 relative (to sqrt(2 M E_kin)), E_total + E_clean error below 1e-3, and mean
  # h|div B|/|B| below 0.02 at every output.
  run $MPI -n 2 $BIN -options_file $(dirname $0)/../../options/orszag_tang.opts -nx 96 -output_dir $W/ot -quiet
  M=$(awk 'BEGIN{print 25/(36*3.141592653589793)}')
  check "momentum drift" $(awk -F, -v M=$M 'NR==2{px=$8;py=$9;e=$4} NR>2{d=sqrt(($8-px)^2+($9-py)^2)/sqrt(2*M*e); if(d>mx)mx=d} END{print mx+0}' $W/ot/diagnostics.csv) "<" 1e-10
  check "energy error" $(awk -F, 'NR==2{e=$7+$13} END{d=($7+$13-e)/e; print d<0?-d:d}' $W/ot/diagnostics.csv) "<" 1e-3
  check "max over time of mean h|divB|/|B|" $(awk -F, 'NR>2{if($11>mx)mx=$11} END{print mx}' $W/ot/diagnostics.csv) "<" 0.02
  check "final time" $(awk -F, 'END{print $2}' $W/ot/diagnostics.csv) ">=" 0.49999
  ;;
alfven)
  # Circularly polarised Alfven wave (2D, 30 degrees, options/alfven_wave.opts: M6, the leapfrog)
  # after one period at nx = 16, 32, 64: L1 error of B_perp against the exact solution
  # (tests/cases/alfven_error.cpp; 1.75e-2, 4.50e-3, 1.17e-3 measured) decreases with order >= 1.8
  # and at nx = 64 is no worse than Phantom's published 5.67e-3 (Price et al. 2018).
  declare -A L
  for nx in 16 32 64; do
    run $MPI -n 2 $BIN -options_file $(dirname $0)/../../options/alfven_wave.opts -nx $nx -output_dir $W/a$nx -quiet
    last=$(ls $W/a$nx/snap_*.h5 | tail -1)
    read -r _ _ _ b z < <($B/tests/alfven_error $last 30)
    L[$nx]=$b; echo "nx=$nx L1 B_perp = $b, L1 B_z = $z"
  done
  check "L1 B_perp nx=64" ${L[64]} "<=" 5.67e-3
  check "order 16 -> 64" $(awk -v a=${L[16]} -v b=${L[64]} 'BEGIN{print log(a/b)/log(4)}') ">=" 1.8
  check "order 32 -> 64" $(awk -v a=${L[32]} -v b=${L[64]} 'BEGIN{print log(a/b)/log(2)}') ">=" 1.5
  # The file's kick-drift-kick leapfrog (2.5D: v_z and B_z live, z stays 0) on 1 rank: relative L2
  # error of B after one period at nx 32 below 1e-2 (7.0e-3 measured; RK4 7.9e-3) and the energy
  # conserved to 1e-4 (1.0e-5 measured). Drifting the inactive z axis with v_z had made it lose 1%
  # by t = 0.3 and blow up by t = 0.76.
  run $BIN -options_file $(dirname $0)/../../options/alfven_wave.opts -nx 32 -output_dir $W/lf -quiet
  check "leapfrog relative L2 error of B, nx=32" $(awk '/B error against the exact/{print $NF}' $W/log) "<" 1e-2
  check "leapfrog energy drift, nx=32" $(awk -F, 'NR==2{e=$7} END{d=($7-e)/e; print d<0?-d:d}' $W/lf/diagnostics.csv) "<" 1e-4
  ;;
divb_advection)
  # div B advection (Tricco & Price 2012) at nx = 64 to t = 2: mean h|div B|/|B| with constrained
  # cleaning at least 30 times lower than without cleaning; magnetic + cleaning energy ends below
  # its start and never rises by more than the time-integration error (1e-6 relative per step).
  for cl in constrained none; do
    run $MPI -n 2 $BIN -options_file $(dirname $0)/../../options/divb_advection.opts -nx 64 -mhd_cleaning $cl -output_dir $W/$cl -quiet
  done
  c=$(awk -F, 'END{print $11}' $W/constrained/diagnostics.csv); n=$(awk -F, 'END{print $11}' $W/none/diagnostics.csv)
  echo "mean h|divB|/|B| at t=2: constrained $c, none $n"
  check "reduction factor" $(awk -v c=$c -v n=$n 'BEGIN{print n/c}') ">=" 30
  check "final time" $(awk -F, 'END{print $2}' $W/constrained/diagnostics.csv) ">=" 1.99999
  check "E_mag+E_clean change" $(awk -F, 'NR==2{e0=$6+$13} END{print ($6+$13-e0)/e0}' $W/constrained/diagnostics.csv) "<" 0
  check "largest rise per step" $(awk -F, 'NR==2{p=$6+$13;e0=p} NR>2{d=$6+$13-p; if(d>mx)mx=d; p=$6+$13} END{print mx/e0}' $W/constrained/diagnostics.csv) "<" 1e-6
  ;;
brio_wu)
  # Brio-Wu shock tube at t = 0.1 (nx = 800, Borve subtraction, tp13 resistivity): no particle
  # disorder (max |v_y| below 2 everywhere; the exact minimum is about -1.6) and the left and right
  # states far from the waves (fast rarefaction heads at x = -0.19 and 0.37) unchanged to 1e-3.
  run $BIN -options_file $(dirname $0)/../../options/brio_wu.opts -output_dir $W/bw -quiet
  S0=$W/bw/snap_00000.h5; S=$W/bw/snap_00001.h5
  check "max |v_y|" $($CMP maxabs $S v 1) "<" 2
  for f in "rho 0" "P 0" "B 1" "v 0"; do
    set -- $f
    [ $1 = v ] && continue  # v is 0 initially: checked below as an absolute bound
    $CMP unchanged $S0 $S $1 $2 -0.48 -0.3 1e-3 || fail=1
    $CMP unchanged $S0 $S $1 $2 0.45 0.49 1e-3 || fail=1
  done
  ;;
mhd_smooth_mu0)
  # -mhd_smooth_every: kernel-averaging B every step lowers the div B error of the div B advection
  # problem (no cleaning, t = 0.3) by more than 20% and removes magnetic energy.
  # -mhd_mu0: B -> B sqrt(mu0) with mu0 = 2 gives the same motion (x, v after 5 steps to 1e-12).
  for sm in 0 1; do
    run $BIN -setup divb_advection -nx 48 -mhd_cleaning none -mhd_smooth_every $sm -t_final 0.3 -output_dir $W/s$sm -quiet
  done
  check "div B error ratio smoothed/unsmoothed" $(awk -F, 'FNR==1{next} {v[FILENAME]=$11} END{print v[ARGV[2]]/v[ARGV[1]]}' $W/s0/diagnostics.csv $W/s1/diagnostics.csv) "<" 0.8
  check "E_mag ratio smoothed/unsmoothed" $(awk -F, 'FNR==1{next} {v[FILENAME]=$6} END{print v[ARGV[2]]/v[ARGV[1]]}' $W/s0/diagnostics.csv $W/s1/diagnostics.csv) "<" 1
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.3 -lattice_v0 0.1 -max_steps 5 -t_final 1 -output_dir $W/m1 -quiet
  run $BIN -setup lattice -dim 2 -nx 32 -lattice_B0 0.42426406871192851 -lattice_v0 0.1 -mhd_mu0 2 -max_steps 5 -t_final 1 -output_dir $W/m2 -quiet
  $CMP diff $W/m1/snap_00001.h5 $W/m2/snap_00001.h5 x,v,rho,u,divB_err 1e-12 || fail=1
  ;;
potentials_loop)
  # Current loop (Gardiner & Stone 2005) at nx = 64 with the particles displaced by 0.2 spacings
  # (-loop_noise; on the perfect lattice a uniform flow only translates them and every formulation
  # keeps the loop exactly) to t = 2. Measured (E_mag(2)/E_mag(0); mean, max of h|div B|/max|B| at t = 2):
  #   b, no cleaning      1.0037; 6.9e-3, 0.28
  #   vector_potential    1.0164; 3.7e-5, 9.4e-4  (both gauges alike: A_z stays on its particle in 2D)
  #   euler_potentials    1.0164; 3.7e-5, 9.4e-4  (alpha = A_z, beta = z: the same B)
  # The vector potential must keep E_mag within [0.98, 1.03], no lower than direct B without
  # cleaning, and its SPH div B of curl A below mean 1e-4 and max 3e-3 (50 times below direct B).
  # Euler potentials: E_mag within 5%; their div B vanishes in the continuum (div(grad alpha x
  # grad beta) = 0); the SPH difference operators commute on the regular lattice, so there
  # (no noise, t = 0) the SPH div B is round-off: max h|div B|/max|B| < 1e-13.
  base="-setup current_loop -nx 64 -loop_noise 0.2 -t_final 2 -quiet"
  run $BIN $base -mhd_cleaning none -output_dir $W/b
  run $BIN $base -mhd_formulation vector_potential -output_dir $W/vp
  run $BIN $base -mhd_formulation vector_potential -mhd_vp_gauge none -output_dir $W/vpn
  run $BIN $base -mhd_formulation euler_potentials -output_dir $W/ep
  ratio() { awk -F, 'NR==2{e0=$6} END{print $6/e0}' $1/diagnostics.csv; }
  rb=$(ratio $W/b); rv=$(ratio $W/vp); rn=$(ratio $W/vpn); re=$(ratio $W/ep)
  echo "E_mag(2)/E_mag(0): b none $rb, vector potential $rv (gauge none $rn), Euler potentials $re"
  check "E_mag retained, vector potential" $rv ">=" 0.98; check "E_mag gain, vector potential" $rv "<=" 1.03
  check "E_mag retained, vector potential gauge none" $rn ">=" 0.98
  check "vector potential minus direct B (no cleaning)" $(awk -v a=$rv -v b=$rb 'BEGIN{print a-b}') ">=" 0
  read -r mb xb < <($CMP divb $W/b/snap_00001.h5); read -r mv xv < <($CMP divb $W/vp/snap_00001.h5)
  echo "mean, max h|divB|/max|B| at t = 2: b none $mb $xb, vector potential $mv $xv"
  check "mean h|div B|/max|B|, curl A" $mv "<" 1e-4; check "max h|div B|/max|B|, curl A" $xv "<" 3e-3
  check "div B reduction vs direct B" $(awk -v a=$mb -v b=$mv 'BEGIN{print a/b}') ">=" 50
  check "E_mag change, Euler potentials" $(awk -v r=$re 'BEGIN{d=r-1; print d<0?-d:d}') "<" 0.05
  run $BIN -setup current_loop -nx 64 -mhd_formulation euler_potentials -t_final 0 -output_dir $W/el -quiet
  read -r me xe < <($CMP divb $W/el/snap_00000.h5)
  check "max h|div B|/max|B|, Euler potentials on the lattice" $xe "<" 1e-13
  ;;
potentials_uniform)
  # A uniform field B = (0.3, -0.2, 0) in the uniform flow v = (2, 1) (current loop setup with
  # -loop_A0 0 -loop_Bext) on the lattice, to t = 0.5: B unchanged to 1e-10 relative in every
  # formulation, gauge, smoothing and with the Euler-potential dissipation (measured 2e-15 - 6e-15).
  for f in "b" "b -mhd_cleaning constrained" "vector_potential" "vector_potential -mhd_vp_gauge none" "vector_potential -mhd_vp_smooth" \
           "euler_potentials" "euler_potentials -mhd_ep_diss 1"; do
    run $BIN -setup current_loop -nx 32 -loop_A0 0 -loop_Bext 0.3,-0.2 -mhd_formulation $f -t_final 0.5 -output_dir $W/u -quiet
    $CMP diff $W/u/snap_00000.h5 $W/u/snap_00001.h5 B 1e-10 | sed "s/^/[$f] /" || fail=1
  done
  ;;
potentials_switch)
  # The Orszag-Tang initial field built as B, as A_z = B0 (cos 2 pi y/(2 pi) + cos 4 pi x/(4 pi)) and as
  # alpha = A_z, beta = z gives the same B to the SPH interpolation error of curl A: max|dB|/max|B|
  # below 1.2e-2 at nx = 64 (measured 8.6e-3) and second order (2.2e-3 at nx = 128: order >= 1.8 from
  # 32 to 64); the two potential forms give the identical B (1e-12).
  declare -A E
  for nx in 32 64; do
    for f in b vector_potential euler_potentials; do
      run $BIN -setup orszag_tang -nx $nx -mhd_formulation $f -t_final 0 -output_dir $W/$f$nx -quiet
    done
    E[$nx]=$($CMP diff $W/b$nx/snap_00000.h5 $W/vector_potential$nx/snap_00000.h5 B 1 | awk '{print $4}')
    $CMP diff $W/vector_potential$nx/snap_00000.h5 $W/euler_potentials$nx/snap_00000.h5 B 1e-12 | sed "s/^/nx=$nx A vs alpha,beta: /" || fail=1
  done
  check "max|B(curl A) - B|/max|B| nx=64" ${E[64]} "<" 1.2e-2
  check "order 32 -> 64" $(awk -v a=${E[32]} -v b=${E[64]} 'BEGIN{print log(a/b)/log(2)}') ">=" 1.8
  ;;
potentials_ranks)
  # 3D vector potential (Roberts flow seed, both gauges, with smoothing) and Euler potentials with
  # dissipation (Orszag-Tang): B and the full RHS on 1, 2 and 4 ranks agree to 1e-12 relative (B of
  # ghosts through the halo); 10 steps + restart + 10 steps equal 20 steps to the last bit with the
  # uniform background parts (-loop_Bext) restored from the snapshot.
  for c in "-setup roberts_flow -nx 8 -roberts_kz 1 -mhd_formulation vector_potential" \
           "-setup roberts_flow -nx 8 -roberts_kz 1 -mhd_formulation vector_potential -mhd_vp_gauge none -mhd_vp_smooth" \
           "-setup orszag_tang -nx 48 -mhd_formulation euler_potentials -mhd_ep_diss 0.5"; do
    for n in 1 2 4; do run $MPI -n $n $BIN $c -t_final 0 -output_dir $W/r$n -quiet; done
    for n in 2 4; do
      $CMP diff $W/r1/snap_00000.h5 $W/r$n/snap_00000.h5 B,restart/rate 1e-12 | awk -v p="[$c] np=$n: " '{print p $0}' || fail=1
    done
  done
  for f in vector_potential euler_potentials; do
    base="-setup current_loop -nx 32 -loop_noise 0.2 -loop_Bext 1e-3,0 -mhd_formulation $f -t_final 10 -quiet"
    run $MPI -n 2 $BIN $base -max_steps 20 -output_dir $W/a
    run $MPI -n 2 $BIN $base -max_steps 10 -output_dir $W/b
    run $MPI -n 2 $BIN $base -max_steps 10 -output_dir $W/b -restart $W/b/snap_00001.h5
    $CMP diff $W/a/snap_00001.h5 $W/b/snap_00001.h5 x,v,B,restart/state 0 | sed "s/^/[$f restart] /" || fail=1
  done
  ;;
roberts_dynamo)
  # Kinematic Roberts-flow dynamo (options/roberts_flow.opts: vector potential, pseudo-Lorenz gauge,
  # fixed particles, k = U0 = 1, k_z = 0.5) with Ohmic resistivity. Rm = U0/(eta k) = 0.5, well below
  # the critical Rm (about 2 at this k_z: s = +0.016 measured at Rm = 2): E_mag decays, fitted rate
  # s < -0.5 (measured -0.93; pure diffusion of the seed would give -2 eta k_z^2 = -1.0). Rm = 5:
  # E_mag grows, s > 0.1 at nx = 8 and 10, and the two rates agree within 10% (measured 0.264 and
  # 0.270; 0.2745 at nx 12 and 0.2773 at the case's nx 20, see the README).
  O="-options_file $(dirname $0)/../../options/roberts_flow.opts -diag_every 5 -output_dt 0"
  rate() { sed -n 's/^growth rate of E_mag: s = \([^ ]*\).*/\1/p' $W/log; }
  run $BIN $O -nx 8 -mhd_eta 2 -t_final 10 -fit_growth_from 3 -output_dir $W/low -quiet
  sl=$(rate); check "growth rate Rm = 0.5" $sl "<" -0.5
  check "E_mag(10)/E_mag(0) at Rm = 0.5" $(awk -F, 'NR==2{e0=$6} END{print $6/e0}' $W/low/diagnostics.csv) "<" 1e-2
  declare -A S
  for nx in 8 10; do
    run $BIN $O -nx $nx -mhd_eta 0.2 -t_final 20 -fit_growth_from 5 -output_dir $W/r$nx -quiet
    S[$nx]=$(rate); check "growth rate Rm = 5 nx = $nx" ${S[$nx]} ">" 0.1
  done
  check "relative difference of the rates, nx = 8 vs 10" $(awk -v a=${S[8]} -v b=${S[10]} 'BEGIN{d=(a-b)/b; print d<0?-d:d}') "<" 0.1
  ;;
roberts_reference)
  # The independent reference (reference/roberts_eigen.cpp, Fourier-Galerkin eigenvalues of
  # curl(v x B) + eta Laplacian(B) for the Roberts flow), first on its own:
  # U0 = 0: the rates are -eta |q|^2 of the lowest mode, q = (0, 0, k_z) for m + n even (-eta k_z^2)
  # and (k, 0, k_z) for m + n odd (-eta (k^2 + k_z^2)), to round-off.
  REF=$B/bin/roberts-reference
  refrate() { sed -n 's/^field growth rate: Re s = \([^ ]*\).*/\1/p' $W/log; }
  run $REF -u0 0 -eta 0.3 -kz 0.5 -N 4; check "pure diffusion, even class: Re s + eta kz^2" $(awk -v s=$(refrate) 'BEGIN{d=s+0.3*0.25; print d<0?-d:d}') "<" 1e-12
  run $REF -u0 0 -eta 0.3 -kz 0.5 -N 4 -parity odd; check "pure diffusion, odd class: Re s + eta (k^2 + kz^2)" $(awk -v s=$(refrate) 'BEGIN{d=s+0.3*1.25; print d<0?-d:d}') "<" 1e-12
  # Rm -> 0 (U0 = 1e-2, eta = k = 1): second-order perturbation theory about the mean field (the
  # fluctuation b = [(B.grad)v - i k_z v_z B]/(2 eta k^2) of the (+-1, +-1) modes, its EMF <v x b>) gives
  # Re s = -eta k_z^2 + (U0^2/(2 eta k^2)) (k_z k/sqrt(2) - k_z^2/2) + O(U0^4): the alpha effect
  # U0^2/(2 sqrt(2) eta k) less a turbulent diffusivity. Relative error of the O(U0^2) part: 1.5e-5 measured.
  run $REF -u0 1e-2 -eta 1 -kz 0.5 -N 4
  check "low-Rm alpha effect: relative error of (Re s + eta kz^2)" $(awk -v s=$(refrate) 'BEGIN{a=0.5e-4*(0.5/sqrt(2)-0.125); d=(s+0.25-a)/a; print d<0?-d:d}') "<" 1e-3
  # Fourier truncation at Rm = 5, k_z = 0.5: |s(N) - s(10)| = 1.0e-3, 1.3e-5, 7.0e-8 at N = 4, 6, 8.
  declare -A R
  for N in 4 6 8 10; do run $REF -kz 0.5 -rm 5 -N $N; R[$N]=$(refrate); done
  check "truncation error N = 6" $(awk -v a=${R[6]} -v b=${R[10]} 'BEGIN{d=a-b; print d<0?-d:d}') "<" 1e-4
  check "truncation error N = 8" $(awk -v a=${R[8]} -v b=${R[10]} 'BEGIN{d=a-b; print d<0?-d:d}') "<" 1e-6
  check "truncation error shrinks, (N = 4 / N = 8)^2" $(awk -v a=${R[4]} -v b=${R[8]} -v c=${R[10]} 'BEGIN{print (a-c)^2/((b-c)^2+1e-300)}') ">" 100
  # SPH (options/roberts_flow.opts at its nx 20, fit from t = 10; t_final 16 here, 30 in the file:
  # from t_final 16 to 20 the fitted rate moves by 0.4%, 0.05% and 0.01% at the three k_z) against the reference E_mag rate 2 Re s at
  # Rm = 5 (reference 0.21416, 0.27827, 0.16687 at k_z = 0.3, 0.5, 0.8). Measured SPH at nx 20:
  # 0.2152 (+0.5%), 0.2772 (-0.4%), 0.1604 (-3.9%; the bound leaves 1.1%). The error is the
  # resolution, second order:
  # at k_z = 0.8 s = 0.1251, 0.1485, 0.1566, 0.1604 at nx 8, 12, 16, 20 (fit to t = 20), error
  # 2.6/nx^2; at nx 12 k_z = 0.8 misses by 11%.
  O="-options_file $(dirname $0)/../../options/roberts_flow.opts -t_final 16 -output_dt 0 -quiet"
  rate() { sed -n 's/^growth rate of E_mag: s = \([^ ]*\).*/\1/p' $W/log; }
  declare -A REFS
  for kz in 0.3 0.5 0.8; do run $REF -kz $kz -rm 5; REFS[$kz]=$(sed -n 's/.*E_mag growth rate: \([^ ]*\).*/\1/p' $W/log); done
  declare -A SR
  for kz in 0.3 0.5 0.8; do
    run $MPI -n 2 $BIN $O -roberts_kz $kz -output_dir $W/s$kz
    SR[$kz]=$(rate)
    check "SPH (the case's nx 20) vs reference E_mag rate, Rm = 5, k_z = $kz (SPH ${SR[$kz]}, reference ${REFS[$kz]}): relative difference" \
      $(awk -v a=${SR[$kz]} -v b=${REFS[$kz]} 'BEGIN{d=(a-b)/b; print d<0?-d:d}') "<" 0.05
  done
  # The convergence behind it, at nx 12 (a resolution override): the error at k_z = 0.8 falls as
  # nx^-2 (ratio (20/12)^2 = 2.78; 2.84 measured), and the Richardson extrapolation of nx 12 and
  # 20 lands on the reference (+0.13% measured).
  O12="$O -nx 12"
  run $MPI -n 2 $BIN $O12 -roberts_kz 0.8 -output_dir $W/s12
  s12=$(rate)
  check "k_z = 0.8: SPH error nx 12 / nx 20 (order 2: 2.78)" $(awk -v a=$s12 -v b=${SR[0.8]} -v r=${REFS[0.8]} 'BEGIN{print (r-a)/(r-b)}') ">" 2.2
  check "k_z = 0.8: Richardson (nx 12, 20) vs reference ${REFS[0.8]}: relative difference" \
    $(awk -v a=$s12 -v b=${SR[0.8]} -v r=${REFS[0.8]} 'BEGIN{x=b+(b-a)/(400/144-1); d=(x-r)/r; print d<0?-d:d}') "<" 0.01
  # The B formulation on the same fixed particles (Eulerian dB/dt = curl(v x B) by the difference curl,
  # mhd/potentials.cpp) against the vector potential, both at nx 12, k_z = 0.5: equal to the 6 printed
  # digits (on the uniform lattice the difference operators commute, so the two are one scheme up
  # to the initial B = curl A); div B (mean h|div B|/|B|) stays at round-off, 3.0e-16 measured (2.6e-16 at -sph_cfl 0.3); with
  # constrained cleaning the same rate (psi stays 0; measured, not run here).
  run $MPI -n 2 $BIN $O12 -output_dir $W/a12
  sa12=$(rate)
  for cl in none; do
    run $MPI -n 2 $BIN $O12 -mhd_formulation b -mhd_cleaning $cl -output_dir $W/b$cl
    check "B formulation ($cl cleaning) vs vector potential, k_z = 0.5, nx 12: relative difference of the rates" \
      $(awk -v a=$(rate) -v b=$sa12 'BEGIN{d=(a-b)/b; print d<0?-d:d}') "<" 1e-4
    check "B formulation ($cl cleaning): largest mean h|div B|/|B|" $(awk -F, 'NR>1&&$11>m{m=$11} END{print m+0}' $W/b$cl/diagnostics.csv) "<" 1e-10
  done
  # Critical Rm at k_z = 0.5: reference 1.74672 (bisection of the eigenvalue). SPH at nx 12 (a
  # resolution override): s = -0.0809 and +0.0448 at Rm = 1.5 and 2 (fit to t = 20; reference
  # -0.0703, +0.0557); their linear zero, 1.822, is +4.3% (also to t = 16).
  run $REF -kz 0.5 -rm_critical -N 6
  rc=$(sed -n 's/^critical Rm: \([^ ]*\).*/\1/p' $W/log)
  run $MPI -n 2 $BIN $O12 -mhd_eta 0.6666666667 -output_dir $W/c1; s1=$(rate)
  run $MPI -n 2 $BIN $O12 -mhd_eta 0.5 -output_dir $W/c2; s2=$(rate)
  check "critical Rm at k_z = 0.5, SPH at nx 12 (zero of s between Rm 1.5 and 2) vs reference $rc: relative difference" \
    $(awk -v a=$s1 -v b=$s2 -v r=$rc 'BEGIN{x=1.5+0.5*(-a)/(b-a); d=(x-r)/r; print d<0?-d:d}') "<" 0.1
  ;;
potentials_ar)
  # Artificial resistivity on the vector potential (-mhd_ar, mhd/potentials.cpp): the B scheme's pair Laplacian acting on
  # A', with the heating du_i/dt = -Y_i.(dA'_i/dt)/m_i, Y = dE_mag/dA'. Energy budget by tests/energy_rate (rates of E
  # along the RHS by central differences, -sph_htol 1e-12), Orszag-Tang -nx 32 (options/orszag_tang_vp.opts), 2 ranks,
  # at t = 0 and at t = 0.2 (shocks forming):
  #  - with -mhd_vp_curl difference its heating equals the magnetic energy it removes: |dE_tot/dt with tp13 - without|
  #    / |its dE_mag/dt|: 1.9e-9 (t = 0) and 0 to print precision (t = 0.2) measured, bound 1e-6. The earlier heating from
  #    |B_i - B_j|^2 missed by 1.2% at t = 0 and 8% at t = 0.2;
  #  - with -mhd_vp_curl corrected (as shipped, -mhd_ar const) Y is the corrected curl's (U of every neighbour in the
  #    halo): 1.1e-9 at t = 0 and 0 to print precision at t = 0.2 measured, bound 1e-6 (Y of the difference curl, used
  #    before: 3.7% at t = 0.2);
  #  - it removes magnetic energy at the rate of the B scheme's resistivity: at t = 0 dE_mag/dt = -5.78e-3 against
  #    -6.08e-3 for -mhd_formulation b (ratio 0.95), bound [0.8, 1.25].
  # It acts in a run: E_mag(0.5) with tp13 over without, -nx 32: 0.908 measured, bound 0.98.
  OT="-options_file $(dirname $0)/../../options/orszag_tang_vp.opts -nx 32 -quiet"
  ER="$MPI -n 2 $B/tests/energy_rate $OT -sph_htol 1e-12 -er_eps 1e-5 -output_dir $W/er"
  rates() { awk -v p=$1 '$1==p{print $4, $6}' $W/log; }  # dE_mag/dt, dE_tot/dt along F restricted to part p
  mismatch() { awk -v a=$1 -v b=$2 -v m=$3 -v n=$4 'BEGIN{d=a-b; r=m-n; printf "%.3e", (d<0?-d:d)/(r<0?-r:r)}'; }
  run $MPI -n 2 $BIN $OT -mhd_vp_curl difference -t_final 0.2 -output_dt 0.2 -output_dir $W/s
  for st in "t = 0:" "t = 0.2:-restart $W/s/snap_00001.h5"; do
    lab=${st%%:*}; rs=${st#*:}
    run $ER $rs -mhd_vp_curl difference -mhd_ar tp13; read -r m1 e1 < <(rates field); read -r a1 t1 < <(rates all)
    run $ER $rs -mhd_vp_curl difference -mhd_ar none; read -r m0 e0 < <(rates field); read -r a0 t0 < <(rates all)
    check "$lab resistive dE_mag/dt" $(awk -v a=$m1 -v b=$m0 'BEGIN{print a-b}') "<" 0
    check "$lab difference curl: |dE_tot/dt(tp13) - dE_tot/dt(none)| / |resistive dE_mag/dt|" $(mismatch $t1 $t0 $m1 $m0) "<" 1e-6
    [ "$lab" = "t = 0" ] && rvp=$(awk -v a=$m1 -v b=$m0 'BEGIN{print a-b}')
  done
  for st in "t = 0:" "t = 0.2:-restart $W/s/snap_00001.h5"; do
    lab=${st%%:*}; rs=${st#*:}
    run $ER $rs -mhd_ar const; read -r m1 e1 < <(rates field); read -r a1 t1 < <(rates all)
    run $ER $rs -mhd_ar none; read -r m0 e0 < <(rates field); read -r a0 t0 < <(rates all)
    check "$lab corrected curl: |dE_tot/dt(const) - dE_tot/dt(none)| / |resistive dE_mag/dt|" $(mismatch $t1 $t0 $m1 $m0) "<" 1e-6
  done
  run $B/tests/energy_rate -options_file $(dirname $0)/../../options/orszag_tang.opts -nx 32 -quiet -sph_htol 1e-12 -er_eps 1e-5 -output_dir $W/erb -mhd_ar tp13
  rb=$(awk '$1=="field"{print $4}' $W/log)
  check "t = 0: resistive dE_mag/dt, vector potential / B scheme (at least)" $(awk -v a=$rvp -v b=$rb 'BEGIN{printf "%.4f", a/b}') ">" 0.8
  check "t = 0: resistive dE_mag/dt, vector potential / B scheme (at most)" $(awk -v a=$rvp -v b=$rb 'BEGIN{printf "%.4f", a/b}') "<" 1.25
  run $MPI -n 2 $BIN $OT -mhd_vp_curl difference -mhd_ar tp13 -output_dt 0.5 -output_dir $W/vp
  run $MPI -n 2 $BIN $OT -mhd_vp_curl difference -mhd_ar none -output_dt 0.5 -output_dir $W/vp0
  check "E_mag(0.5) with tp13 / without -mhd_ar" $(paste -d, <(tail -1 $W/vp/diagnostics.csv) <(tail -1 $W/vp0/diagnostics.csv) | awk -F, '{printf "%.4f", $6/$19}') "<" 0.98
  ;;
potentials_options)
  # The formulation and kinematic options and values are in -help; unknown values, incompatible
  # combinations and a setup without Euler potentials exit non-zero naming the option (and setup).
  $BIN -help > $W/h 2>&1 || { echo "FAIL -help exit status"; fail=1; }
  for o in -mhd_formulation vector_potential euler_potentials -mhd_vp_gauge pseudo_lorenz -mhd_vp_smooth -mhd_ep_diss \
           -kinematic_flow roberts -roberts_u0 -roberts_k -roberts_kz -roberts_B0 -kinematic_particles moving -fit_growth_from -loop_Bext -loop_noise roberts_flow; do
    grep -q -- "$o" $W/h && echo "ok   $o listed" || { echo "FAIL $o missing from -help"; fail=1; }
  done
  OT="-options_file $(dirname $0)/../../options/orszag_tang.opts -mhd_cleaning none -mhd_ar none"
  expect() { # expect TEXT options...
    local text=$1; shift
    if $BIN "$@" -t_final 0 -output_dir $W/x > $W/o 2>&1; then echo "FAIL exit 0 for: $*"; fail=1; return; fi
    if grep -q -- "$text" $W/o; then echo "ok   '$*' -> $(grep -m1 -- "$text" $W/o)"; else echo "FAIL no '$text' in output of: $*"; cat $W/o; fail=1; fi
  }
  expect mhd_formulation $OT -mhd_formulation bogus
  expect mhd_vp_gauge $OT -mhd_formulation vector_potential -mhd_vp_gauge bogus
  expect kinematic_flow $OT -kinematic_flow bogus
  expect mhd_vp_gauge $OT -mhd_vp_gauge none
  expect mhd_ep_diss $OT -mhd_formulation vector_potential -mhd_ep_diss 1
  expect mhd_cleaning -options_file $(dirname $0)/../../options/orszag_tang.opts -mhd_formulation vector_potential
  expect "roberts_flow has no Euler-potential" -setup roberts_flow -mhd_formulation euler_potentials
  expect "mhd_rotor provides no vector potential" -setup mhd_rotor -mhd_formulation vector_potential
  expect roberts_k -setup roberts_flow -mhd_formulation vector_potential -roberts_k 0
  expect mhd_induction -setup roberts_flow -mhd_formulation b -mhd_induction b_over_rho
  expect mhd_ep_diss $OT -mhd_formulation euler_potentials -mhd_ar const
  expect kinematic_flow -setup roberts_flow -mhd_formulation vector_potential -ts_type leapfrog
  expect mhd_eta $OT -mhd_formulation euler_potentials -mhd_eta 0.1
  expect mhd_eta_implicit $OT -mhd_formulation euler_potentials -mhd_eta_implicit
  ;;
diag_reuse)
  # diagnostics.csv rows from the step's last pass (leapfrog: its one force evaluation per step is
  # at the new positions) against rows from a fresh density pass at the state (-diag_fresh): the
  # energies and momenta agree to 1e-12 relative (measured 1e-15; E_mag uses the state's B with
  # the pass's rho, which depends on positions only); div B comes from the force evaluation at the
  # predicted field, within 2% of the fresh pass's at the state (relative to its largest value over
  # the run). 3D Orszag-Tang slab, 2 ranks, 40 steps.
  base="-options_file $(dirname "$0")/../../options/orszag_tang.opts -dim 3 -nx 24 -nz 8 -ts_type leapfrog -max_steps 40 -output_dt 0 -quiet"
  run $MPI -n 2 $BIN $base -output_dir $W/a
  run $MPI -n 2 $BIN $base -output_dir $W/b -diag_fresh
  check "neighbour builds per RHS evaluation" $(awk '/^run summary/{r=$5} /^neighbour lists/{b=$3} END{print b/r}' $W/log) "<=" 1.2
  rel() { paste -d, $W/a/diagnostics.csv $W/b/diagnostics.csv | awk -F, -v c="$1" 'NR>1{n=NF/2; a=$c; b=$(c+n); d=a-b; if(d<0)d=-d; s=a<0?-a:a; if(s<1e-300)s=1; if(d/s>m)m=d/s} END{printf "%.3e", m}'; }
  for c in 4:ekin 5:eint 6:emag 7:etot 13:eclean; do check "max relative difference of ${c#*:}" $(rel ${c%%:*}) "<=" 1e-12; done
  # div B: difference relative to its largest value over the run (it starts near 0)
  check "max difference of divB_mean / its max" $(paste -d, $W/a/diagnostics.csv $W/b/diagnostics.csv | awk -F, 'NR>1{n=NF/2; d=$11-$(11+n); if(d<0)d=-d; if(d>m)m=d; if($11>x)x=$11} END{printf "%.3e", m/x}') "<=" 2e-2
  ;;
list_reuse)
  # Neighbour lists and the halo kept across steps (-migrate_margin 0.25: migration waits until a
  # particle is a quarter cell out of its block) against migration, a new halo and new lists every
  # step (default): the same trajectory to 1e-12 after 50 steps (measured 3e-14), and fewer
  # migrations. 3D Orszag-Tang slab, leapfrog, 2 ranks. -sph_htol 1e-10: with the default 1e-6 the
  # round-off of a different summation order can change a particle's Newton iteration count, and
  # the trajectories then part at the h tolerance (3e-10 after 50 steps), not at round-off.
  base="-options_file $(dirname "$0")/../../options/orszag_tang.opts -dim 3 -nx 24 -nz 8 -ts_type leapfrog -max_steps 50 -output_dt 0 -quiet -sph_htol 1e-10"
  run $MPI -n 2 $BIN $base -output_dir $W/a
  ma=$(awk '/^neighbour lists/{print $8}' $W/log)
  run $MPI -n 2 $BIN $base -output_dir $W/b -migrate_margin 0.25
  mb=$(awk '/^neighbour lists/{print $8}' $W/log)
  check "migrations with -migrate_margin 0.25 / every step" $(awk -v a=$ma -v b=$mb 'BEGIN{print b/a}') "<" 0.5
  $CMP diff $W/a/snap_00001.h5 $W/b/snap_00001.h5 x,v,rho,h,u,B,psi 1e-12 || fail=1
  ;;
kernels_cases)
  # Issue 10 item 1: every kernel runs the six cases (an h that outgrows its neighbour list is
  # searched again, never the end of a run): 50 steps each at a reduced resolution, and the full
  # Sod tube (nx 200, t = 0.2) under L1 thresholds about 15% above the errors measured:
  #   kernel       rho       v         P
  #   m4           9.42e-3   2.82e-2   9.38e-3
  #   m5           9.48e-3   2.88e-2   9.41e-3
  #   m6           9.44e-3   2.87e-2   9.37e-3
  #   wendland_c2  1.20e-2   2.88e-2   1.15e-2
  #   wendland_c4  9.60e-3   2.87e-2   9.56e-3
  #   wendland_c6  9.03e-3   2.77e-2   8.95e-3
  #   gaussian     9.43e-3   2.88e-2   9.38e-3   (shifted, continuous at q = 3; unshifted: 9.39e-3, 2.87e-2, 9.33e-3)
  O=$(dirname $0)/../../options
  for k in m4 m5 m6 wendland_c2 wendland_c4 wendland_c6 gaussian; do
    run $BIN -options_file $O/sod.opts -nx 200 -sph_kernel $k -output_dir $W/s_$k -quiet
    read -r _ _ _ _ _ r v p u < <($SODERR $W/s_$k/snap_00001.h5)
    lr=1.1e-2; lp=1.1e-2; [ $k = wendland_c2 ] && { lr=1.4e-2; lp=1.35e-2; }
    check "Sod L1 rho [$k]" $r "<" $lr; check "Sod L1 v [$k]" $v "<" 3.3e-2; check "Sod L1 P [$k]" $p "<" $lp
    for c in "sod_3d -nx 12" "kelvin_helmholtz -nx 32" "orszag_tang -nx 32" "alfven_wave -nx 16" "brio_wu -nx 200"; do
      set -- $c
      run $BIN -options_file $O/$1.opts $2 $3 -sph_kernel $k -max_steps 50 -output_dir $W/c -quiet
      # 50 steps, or t_final in fewer (the coarse runs take larger steps)
      check "steps of $1 [$k] (50, or t_final reached)" $(awk '/ to [0-9.e+-]*$/{tf=$NF} /^spmhd: done,/{print ($3 == 50 || $NF + 0 >= tf - 1e-12) ? $3 : -$3}' $W/log) ">" 0
    done
  done
  ;;
reliability)
  # Issue 10 items 5, 7, 8, 9: restart, signals, wall time, state guard, error paths that leak nothing.
  expect() { # expect TEXT command...   (non-zero exit, one line naming the culprit)
    local text=$1; shift
    if timeout 60 "$@" > $W/o 2>&1; then echo "FAIL exit 0 for: $*"; fail=1; return; fi
    if grep -q -- "$text" $W/o; then echo "ok   '$*' -> $(grep -m1 -- "$text" $W/o)"; else echo "FAIL no '$text' in output of: $*"; cat $W/o; fail=1; fi
  }
  same_run() { # same_run REF DIR: the same snapshot names, bit-equal snapshots and diagnostics.csv
    local a=$1 b=$2
    if [ "$(cd $a && ls snap_*.h5)" = "$(cd $b && ls snap_*.h5)" ]; then echo "ok   $b: snapshots $(cd $b && ls snap_*.h5 | tr '\n' ' ')"; else echo "FAIL $b: snapshots $(ls $b)"; fail=1; fi
    if cmp -s $a/diagnostics.csv $b/diagnostics.csv; then echo "ok   $b: diagnostics.csv equal ($(wc -l < $b/diagnostics.csv) lines)"; else echo "FAIL $b: diagnostics.csv differs"; diff $a/diagnostics.csv $b/diagnostics.csv | head -5; fail=1; fi
    for f in $a/snap_*.h5; do $CMP diff $f $b/${f##*/} x,v,rho,h,u,B,psi,restart/state,restart/aux,restart/rate 0 > $W/cmp 2>&1 || { echo "FAIL ${f##*/}"; cat $W/cmp; fail=1; }; done
  }
  O=$(dirname $0)/../../options
  OT="$MPI -n 2 $BIN -options_file $O/orszag_tang.opts -nx 48 -t_final 0.3 -output_dt 0.1 -quiet"
  run $OT -output_dir $W/ref  # 136 steps, snap_00000..00003 (about 1 s on 2 cores; RK4 2 s, long enough for -max_walltime 1)
  # Item 5: a run killed after t = 0.2 (its rows after t = 0.2 and no snap_00003 left) and
  # restarted with -restart DIR (newest complete snapshot: snap_00002) leaves the uninterrupted run.
  mkdir -p $W/kill && cp $W/ref/* $W/kill/ && rm $W/kill/snap_00003.* && head -c 2000 /dev/urandom > $W/kill/snap_00009.h5
  run $OT -output_dir $W/kill -restart $W/kill
  grep -q "t = 0.2" $W/log && echo "ok   -restart DIR took snap_00002 (t = 0.2)" || { echo "FAIL -restart DIR"; cat $W/log; fail=1; }
  rm $W/kill/snap_00009.h5; same_run $W/ref $W/kill
  # Item 7: SIGTERM through mpiexec once snap_00001 exists: non-zero exit, the signal named, a
  # restart snapshot; the restart from it repeats the uninterrupted run bit for bit.
  # (RK4 to t = 0.6 here, about 3.5 s on 2 cores: the signal takes up to a second through mpiexec,
  # and the run must not end before it arrives, also under load)
  OT4="$OT -ts_type rk -t_final 0.6"
  run $OT4 -output_dir $W/ref4
  $OT4 -output_dir $W/sig > $W/sig.log 2>&1 & pid=$!
  for i in $(seq 400); do [ -f $W/sig/snap_00001.xmf ] && break; sleep 0.05; done
  kill -TERM $pid; wait $pid; rc=$?
  check "exit status after SIGTERM" $rc "!=" 0
  grep -q "stopped by SIGTERM after step" $W/sig.log && echo "ok   $(grep -m1 'stopped by' $W/sig.log)" || { echo "FAIL no SIGTERM message"; cat $W/sig.log; fail=1; }
  run $OT4 -output_dir $W/sig -restart $W/sig
  same_run $W/ref4 $W/sig
  # -max_walltime: the same from inside (stops after the step that passes 1 s).
  expect "stopped by -max_walltime" $OT4 -output_dir $W/wall -max_walltime 1
  run $OT4 -output_dir $W/wall -restart $W/wall
  same_run $W/ref4 $W/wall
  # SIGINT on one rank: exit status 128 + 2.
  $BIN -options_file $O/orszag_tang.opts -ts_type rk -nx 32 -t_final 0.3 -quiet -output_dir $W/int > $W/int.log 2>&1 & pid=$!
  for i in $(seq 200); do [ -f $W/int/snap_00000.xmf ] && break; sleep 0.05; done
  sleep 0.3; kill -INT $pid; wait $pid; rc=$?
  check "exit status after SIGINT" $rc "==" 130
  grep -q "stopped by SIGINT" $W/int.log && echo "ok   $(grep -m1 'stopped by' $W/int.log)" || { echo "FAIL no SIGINT message"; cat $W/int.log; fail=1; }
  # Item 8: a NaN in du/dt of one particle (external rates, t >= 0.05) on 2 ranks: the message
  # names the particle, the quantity, the step and the time; the crash file is not a snap_ name; the
  # earlier snapshots stay and restart; a restart from the crash file names the file and the row.
  expect "state guard: particle id [0-9]*: [a-z]*\(\[[0-9]\]\)\? = nan (not finite) after step [0-9]* at t = 0.05" \
    $MPI -n 2 $B/tests/state_guard -options_file $O/sod.opts -output_dt 0.02 -nan_time 0.05 -quiet -output_dir $W/nan
  crash=$(ls $W/nan/crash_*.h5 2>/dev/null | head -1)
  [ -n "$crash" ] && echo "ok   crash file ${crash##*/}" || { echo "FAIL no crash file"; ls $W/nan; fail=1; }
  check "snapshots kept before the NaN" $(ls $W/nan/snap_*.h5 | wc -l) "==" 3
  run $MPI -n 2 $BIN -options_file $O/sod.opts -restart $W/nan -max_steps 1 -quiet -output_dir $W/nan
  expect "restart $crash: row [0-9]*, particle id [0-9]*: .* (not finite)" $BIN -options_file $O/sod.opts -restart $crash -output_dir $W/x
  # Item 9: errors inside a step release everything of the project's (-malloc_dump lists nothing):
  # a resistive solve that fails on purpose, and the state guard's stop.
  expect "resistive solve diverged" $BIN -options_file $O/resistive_diffusion.opts -mhd_eta_implicit -resist_ksp_max_it 1 -resist_ksp_rtol 1e-14 \
    -malloc_debug -malloc_dump -quiet -output_dir $W/leak
  check "bytes left after the failed resistive solve" $(awk '/^\[ *0\] [0-9]+ bytes/{s+=$2} END{print s+0}' $W/o) "==" 0
  expect "state guard" $B/tests/state_guard -options_file $O/sod.opts -nan_time 0.01 -malloc_debug -malloc_dump -quiet -output_dir $W/leak2
  check "bytes left after the state guard's stop" $(awk '/^\[ *0\] [0-9]+ bytes/{s+=$2} END{print s+0}' $W/o) "==" 0
  # Bad input of these items.
  expect "max_walltime" $BIN -setup sod -max_walltime -1 -output_dir $W/x
  mkdir -p $W/empty
  expect "restart $W/empty: the directory holds no complete snapshot" $BIN -setup sod -restart $W/empty -output_dir $W/x
  ;;
*) echo "unknown test $T"; exit 2;;
esac
[ $fail = 0 ] && echo "PASS $T" || echo "FAILED $T"
exit $fail
