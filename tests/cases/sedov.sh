#!/usr/bin/env bash
# Sedov-Taylor blast against the exact solution (ctest case.sedov): sedov.sh BUILD_DIR.
# options/sedov.opts as shipped (3D -setup sedov, E = 1, rho0 = 1, gamma 5/3, P0 = 1e-5, fcc
# lattice, individual time steps at -sph_cfl 0.3) to t = 0.05 at -nx 16 and 32 (5 324 and 48 668
# particles) on 2 ranks, beside the same file with the global step (-ts_leapfrog_individual 0).
# Exact shock radius r_s = (E t^2 / (alpha rho0))^(1/5) = 0.347468 (alpha = 0.493590). From the
# radial density profile (spmhd-render --profile r, 100 bins of width 0.005 to r = 0.5) and the
# exact one at the same bin centres (-reference sedov):
#  - shock radius = radius of the peak of the binned density, refined by the parabola through the
#    peak bin and its neighbours: individual steps +1.34% (nx 16), -0.52% (nx 32); global +1.33%,
#    -0.64%; asserted within 2% for both runs at both resolutions;
#  - L1 = mean of |rho_SPH - rho_exact| over the bins that hold particles (the evacuated interior
#    leaves empty bins on the lattice's shells): individual 0.2646 (nx 16), 0.1911 (nx 32); global
#    0.2642, 0.1884; asserted to decrease with nx, below 0.21 at nx 32, and for individual steps at
#    most 1.1 times the global-step run's at each nx (the peak density, 1.33 and 1.88 against the
#    exact 4, dominates it);
#  - total energy error |E(t) - E(0)| / E(0): individual 1.0e-3 (nx 16), 3.3e-5 (nx 32; the
#    conduction is exchanged pairwise, Rhs::UExchange); global 1.7e-3, 2.1e-3 (made in the first
#    steps of the blast); asserted below 2e-3 (individual) and 3e-3 (global);
#  - momentum |sum m v| / sum m |v| at t = 0.05: 2e-16 (individual; the blast is symmetric, so
#    the kicks at different times leave it at round-off); asserted below 1e-4;
#  - particle evaluations: individual 5.65e5 against 2.87e6 for the global step at nx 32;
#    asserted at least 3 times fewer; force pairs (the run summary's, each pair once per pass)
#    2.11e7 against 8.67e7, 4.1 times fewer (the active particles, at the shock, have more
#    neighbours than the average); asserted at least 3 times fewer;
#  - without the Saitoh & Makino limiter (-ts_leapfrog_limiter 0, nx 32) the shock runs into
#    particles still on steps of up to a whole block: the total energy changes by 0.23 (3.3e-5
#    with it), the L1 is 0.250 (0.191 with it, 1.31 times) and the radius comes out 3.0% long
#    (-0.5% with it); asserted: energy error above 5e-2 and L1 at least 1.15 times the limited
#    run's. (The limiter and the start bins count the neighbours inside the kernel support, so
#    neither depends on -sph_skin.)
# The exact profile written by -reference sedov is checked too: outermost bin with rho > rho0 at r_s
# (to a bin of 5e-6), and in a profile of 1e5 bins ending at r_s the last bin (lambda = 1 - 5e-6) has the
# strong-shock density 4 rho0 ((gamma+1)/(gamma-1)) to 1e-3 (measured 2.4e-4).
set -u -o pipefail
. "$(dirname "$0")/common.sh"
declare -A NEV

RS=$(awk 'BEGIN{printf "%.10f", exp(log(0.05^2 / 0.49359015) / 5)}')
CMP=$B/tests/snapcmp
declare -A L1 NPAIR
for nx in 16 32; do
  for mode in ind glob; do
    d=$W/$mode$nx
    if [ $mode = ind ]; then extra=""; else extra="-ts_leapfrog_individual 0"; fi
    run $MPI -n 2 $BIN -options_file $O/sedov.opts -nx $nx $extra -output_dir $d
    if [ $mode = ind ]; then nev=$(sed -n 's/.* blocks, \([0-9]*\) particle evaluations.*/\1/p' $W/log)
    else nev=$(awk -v n=$(sed -n 's/.*setup sedov, \([0-9]*\) particles.*/\1/p' $W/log) '/^run summary/{print $5*n}' $W/log); fi
    NEV[$mode$nx]=$nev
    NPAIR[$mode$nx]=$(sed -n 's/^neighbour lists: .*; \([0-9]*\) force pairs$/\1/p' $W/log)
    run $R $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -o $d/sph.csv
    run $R $d --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -reference sedov -o $d/exact.csv
    # columns of the pasted file: r, rho_SPH, count, r, rho_exact
    read -r rpk l1 <<<"$(paste -d, $d/sph.csv $d/exact.csv | awk -F, 'NR>1{k=NR-1; r[k]=$1; y[k]=$2; if(y[k]>y[kp]+0) kp=k; if($3>0){a=$2-$5; l1+=a<0?-a:a; n++}}
      END{off=0.5*(y[kp-1]-y[kp+1])/(y[kp-1]-2*y[kp]+y[kp+1]); printf "%.6f %.6f", r[kp]+off*(r[2]-r[1]), l1/n}')"
    L1[$mode$nx]=$l1
    echo "$mode nx $nx: shock radius (density peak) $rpk, exact $RS; L1(rho) $l1; ${NEV[$mode$nx]} particle evaluations"
    if [ $mode = ind ]; then elim=2e-3; else elim=3e-3; fi
    check "energy error |dE|/E [$mode nx $nx]" "$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; print d<0?-d:d}' $d/diagnostics.csv)" "<" $elim
    check "|r_peak / r_s - 1| [$mode nx $nx]" "$(awk -v a=$rpk -v b=$RS 'BEGIN{d=a/b-1; print d<0?-d:d}')" "<" 0.02
  done
  check "L1(rho) individual / global [nx $nx]" "$(awk -v a=${L1[ind$nx]} -v b=${L1[glob$nx]} 'BEGIN{print a/b}')" "<=" 1.1
done
check "L1(rho) [nx 32]" "${L1[ind32]}" "<" 0.21
check "L1(rho) nx 32 / nx 16" "$(awk -v a=${L1[ind32]} -v b=${L1[ind16]} 'BEGIN{print a/b}')" "<" 1
check "momentum |sum m v| / sum m|v| [individual nx 32]" "$($CMP momentum $W/ind32/snap_00005.h5)" "<" 1e-4
check "particle evaluations global / individual [nx 32]" "$(awk -v a=${NEV[glob32]} -v b=${NEV[ind32]} 'BEGIN{print a/b}')" ">=" 3
check "force pairs global / individual [nx 32]" "$(awk -v a=${NPAIR[glob32]} -v b=${NPAIR[ind32]} 'BEGIN{print a/b}')" ">=" 3
run $MPI -n 2 $BIN -options_file $O/sedov.opts -nx 32 -ts_leapfrog_limiter 0 -output_dir $W/nolim
check "energy error without the limiter [nx 32]" "$(awk -F, 'NR==2{e0=$7} END{d=($7-e0)/e0; print d<0?-d:d}' $W/nolim/diagnostics.csv)" ">" 5e-2
run $R $W/nolim --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -o $W/nolim/sph.csv
run $R $W/nolim --profile r -field rho -profile_npts 100 -profile_rmax 0.5 -reference sedov -o $W/nolim/exact.csv
l1nolim=$(paste -d, $W/nolim/sph.csv $W/nolim/exact.csv | awk -F, 'NR>1 && $3>0{a=$2-$5; l1+=a<0?-a:a; n++} END{printf "%.6f", l1/n}')
check "L1(rho) without the limiter / with it [nx 32]" "$(awk -v a=$l1nolim -v b=${L1[ind32]} 'BEGIN{print a/b}')" ">=" 1.15
# The exact profile: in 1e5 bins to r = 0.5 the outermost bin with rho > rho0 is the one holding
# r_s, and a profile of 1e5 bins ending at r_s has the strong-shock density 4 rho0 in its last bin.
run $R $W/ind32 --profile r -field rho -profile_npts 100000 -profile_rmax 0.5 -reference sedov -o $W/shock.csv
check "|outermost exact bin with rho > rho0 - r_s| (bins of 5e-6)" "$(awk -F, -v rs=$RS 'NR>1 && $2>1.000001 {r=$1} END{d=r-rs; print d<0?-d:d}' $W/shock.csv)" "<" 5e-6
run $R $W/ind32 --profile r -field rho -profile_npts 100000 -profile_rmax $RS -reference sedov -o $W/fine.csv
check "|exact rho behind the shock - 4|" "$(awk -F, 'END{d=$2-4; print d<0?-d:d}' $W/fine.csv)" "<" 1e-3
# -reference sedov on a profile it does not describe, or a field it lacks: one-line errors.
expect_error() { # expect_error NAME PATTERN COMMAND...
  local name=$1 pat=$2; shift 2
  if "$@" > $W/err 2>&1; then echo "FAIL $name: exit 0"; fail=1
  elif grep -q -- "$pat" $W/err; then echo "ok   $name"; else echo "FAIL $name: no '$pat' in"; cat $W/err; fail=1; fi
}
expect_error "-reference sedov with --profile x" "-reference sedov needs --profile r" $R $W/ind32 --profile x -field rho -reference sedov -o $W/x.csv
expect_error "-reference sedov with -field vx" "-field must be rho, P or u" $R $W/ind32 --profile r -field vx -reference sedov -o $W/x.csv
exit $fail
