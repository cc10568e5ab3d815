#!/usr/bin/env bash
# Tests of the Python package spmhd (issue 12), driven by ctest: python.sh TEST BUILD_DIR SOURCE_DIR PYTHON
# io:      the readers on a small Orszag-Tang run (test_io.py asserts the numbers).
# module:  2 ranks: set_particles + run() equals the driver's -setup orszag_tang bit for bit; a
#          second module checks the swarm, TS, zero-copy state, step() and external rates (test_module.py).
# example: examples/python/orszag_tang.py steps the case from Python to the driver's snapshot (the
#          state bit for bit, rho, h and P to 1e-14, div B to 1e-12) and plots the density cut.
# install: cmake --install into a prefix; the package imports from there and runs a step with the
#          installed libspmhd.so.
set -u -o pipefail
T=$1; B=$2; S=$3; PY=$4
BIN=$B/bin/spmhd; CMP=$B/tests/snapcmp
MPI="mpiexec --allow-run-as-root --oversubscribe"
W=$(mktemp -d /tmp/spmhd-python-$T.XXXXXX); trap 'rm -rf "$W"' EXIT
export PYTHONPATH=$B/python${PYTHONPATH:+:$PYTHONPATH}
fail=0
run() { "$@" > "$W/log" 2>&1 || { echo "FAIL command: $*"; cat "$W/log"; exit 1; }; echo "ran: $*"; }
ALL=x,v,rho,h,u,B,psi,restart/state,restart/aux,restart/rate

case $T in
io)
  run $BIN -setup orszag_tang -nx 16 -t_final 0.02 -output_dt 0.01 -mhd_cleaning constrained -output_dir $W/ot -quiet
  $PY $S/tests/python/test_io.py $W/ot || fail=1
  ;;
module)
  OT="-options_file $S/options/orszag_tang.opts -nx 32 -max_steps 10 -quiet"
  run $PY $S/examples/ics/orszag_tang_ic.py --nx 32 -o $W/ot.h5
  run $MPI -n 2 $BIN $OT -output_dir $W/ref
  $MPI -n 2 $PY $S/tests/python/test_module.py -ic $W/ot.h5 $OT -setup caller -output_dir $W/py || fail=1
  $CMP diff $W/ref/snap_00001.h5 $W/py/snap_00001.h5 $ALL 0 | sed "s/^/[set_particles np=2] /" || fail=1
  ;;
example)
  OT="-options_file $S/options/orszag_tang.opts -nx 32 -t_final 0.03 -output_dt 0 -quiet"
  run $BIN $OT -output_dir $W/ref
  run $PY $S/examples/python/orszag_tang.py $OT -snapshot $W/py/final.h5 -plot $W/cut.png
  cat $W/log
  # The state bit for bit; rho, h, P and div B to round-off (1.2e-15, 0, 1.2e-15 and 7.9e-14
  # measured): the driver's come from its last step's density pass with the state after the closing
  # kick, the module's from a pass at the same positions after its migration (another summation
  # order). Without the state after the kick, P is off by 2.8e-3 and div B by 0.2 (checked).
  $CMP diff $W/ref/snap_00001.h5 $W/py/final.h5 x,v,u,B,psi,restart/state,restart/aux,restart/rate 0 | sed "s/^/[example vs driver] /" || fail=1
  $CMP diff $W/ref/snap_00001.h5 $W/py/final.h5 rho,h,P 1e-14 | sed "s/^/[example vs driver] /" || fail=1
  $CMP diff $W/ref/snap_00001.h5 $W/py/final.h5 divB 1e-12 | sed "s/^/[example vs driver] /" || fail=1
  # The cut y = 0.3125 at t = 0.03 holds one lattice row (32 particles), rho within 5% of rho0 = 0.221 (0.2141 to 0.2266 measured).
  read -r np lo hi < <(awk '/density cut:/{gsub(/[\[\],;]/," "); print $3, $7, $8}' $W/log)
  if [ "${np:-0}" = 32 ] && awk -v a="$lo" -v b="$hi" 'BEGIN{exit !(a > 0.21 && b < 0.232)}'; then
    echo "ok   density cut: $np particles, rho in [$lo, $hi]"
  else echo "FAIL density cut: '$np' particles, rho in [$lo, $hi]"; fail=1; fi
  if [ "$(stat -c %s $W/cut.png 2>/dev/null || echo 0)" -gt 10000 ]; then echo "ok   $W/cut.png written"; else echo "FAIL no plot"; fail=1; fi
  ;;
install)
  cmake --install $B --prefix $W/prefix > $W/install.log || { echo "FAIL cmake --install"; cat $W/install.log; exit 1; }
  site=$(ls -d $W/prefix/lib*/python3*/site-packages)
  PYTHONPATH=$site $PY - $W/prefix <<'PY' || fail=1
import sys, petsc4py
petsc4py.init([sys.argv[0], "-quiet"])
from petsc4py import PETSc
import spmhd
prefix = sys.argv[1]
m = spmhd.Module(options={"setup": "orszag_tang", "nx": 8})
m.set_from_options(); m.set_up(); m.step()
libs = {l.split()[-1] for l in open("/proc/self/maps") if "libspmhd.so" in l}
ok = spmhd.__file__.startswith(prefix) and libs and all(l.startswith(prefix) for l in libs) and m.steps == 1
print("ok  " if ok else "FAIL", "spmhd from", spmhd.__file__, "with", sorted(libs), "steps", m.steps)
sys.exit(0 if ok else 1)
PY
  ;;
*) echo "unknown test $T"; exit 2 ;;
esac
exit $fail
