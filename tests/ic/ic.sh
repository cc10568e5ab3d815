#!/usr/bin/env bash
# Tests of initial conditions from outside and of the run-long XDMF (issue 12), driven by ctest:
#   ic.sh TEST BUILD_DIR SOURCE_DIR PYTHON
# orszag_tang: examples/ics/orszag_tang_ic.py writes the Orszag-Tang ICs in the SWIFT layout; the
#       run from -setup file -ic_file equals -setup orszag_tang bit for bit (1 and 2 ranks, B and
#       the vector potential, 2D and the 3D slab), and so does the run from the same particles
#       handed to SpmhdSetParticles on an uneven distribution (tests/ic/api_particles, 1 and 2 ranks).
# bad:  broken files and missing options exit non-zero with one line naming the dataset and file.
# xdmf: snapshots.xmf lists every snapshot present with its time, also after a restart.
set -u -o pipefail
T=$1; B=$2; S=$3; PY=$4
BIN=$B/bin/spmhd; CMP=$B/tests/snapcmp; API=$B/tests/api_particles
MPI="mpiexec --allow-run-as-root --oversubscribe"
OT="-options_file $S/options/orszag_tang.opts -nx 32 -max_steps 10 -quiet"
W=$(mktemp -d /tmp/spmhd-ic-$T.XXXXXX); trap 'rm -rf "$W"' EXIT
fail=0
run() { "$@" > "$W/log" 2>&1 || { echo "FAIL command: $*"; cat "$W/log"; exit 1; }; }
on() { local n=$1; shift; if [ "$n" = 1 ]; then "$@"; else $MPI -n "$n" "$@"; fi; }  # on NP command...: 1 rank without mpiexec
same() { # same LABEL A.h5 B.h5 FIELDS: bit-identical fields
  $CMP diff "$2" "$3" "$4" 0 | sed "s/^/[$1] /" || fail=1
}
ALL=x,v,rho,h,u,B,restart/state,restart/aux,restart/rate

case $T in
orszag_tang)
  run $PY $S/examples/ics/orszag_tang_ic.py --nx 32 -o $W/ot.h5
  run $PY $S/examples/ics/orszag_tang_ic.py --nx 16 --nz 4 -o $W/ot3.h5
  for n in 1 2; do
    run on $n $BIN $OT -output_dir $W/ref$n
    # -options_allow_unused: the case file's -nx belongs to -setup orszag_tang, not to -setup file
    run on $n $BIN $OT -setup file -ic_file $W/ot.h5 -output_dir $W/f$n -options_allow_unused
    same "-setup file, orszag_tang.opts np=$n" $W/ref$n/snap_00001.h5 $W/f$n/snap_00001.h5 $ALL,psi
    run on $n $API -api_ic $W/ot.h5 $OT -setup caller -output_dir $W/a$n
    same "SpmhdSetParticles, orszag_tang.opts np=$n" $W/ref$n/snap_00001.h5 $W/a$n/snap_00001.h5 $ALL,psi
  done
  # (-options_allow_unused on the file runs: -nx is an option of -setup orszag_tang)
  C="-nx 32 -mhd_formulation vector_potential -max_steps 10 -t_final 0.5 -quiet"
  run $MPI -n 2 $BIN -setup orszag_tang $C -output_dir $W/refA
  run $MPI -n 2 $BIN -setup file -ic_file $W/ot.h5 $C -output_dir $W/fA -options_allow_unused
  same "-setup file, vector potential np=2" $W/refA/snap_00001.h5 $W/fA/snap_00001.h5 $ALL,A
  C="-nx 16 -nz 4 -max_steps 5 -t_final 0.5 -quiet"
  run $BIN -setup orszag_tang -dim 3 -ot_close_packed 0 $C -output_dir $W/ref3  # the cubic slab of orszag_tang_ic.py
  run $BIN -setup file -ic_file $W/ot3.h5 $C -output_dir $W/f3 -options_allow_unused
  same "-setup file, 3D slab np=1" $W/ref3/snap_00001.h5 $W/f3/snap_00001.h5 $ALL
  ;;
bad)
  run $PY $S/examples/ics/orszag_tang_ic.py --nx 16 -o $W/ot.h5
  # Copies of the ICs with one thing wrong each (one Python run).
  $PY - $W <<'PY' || { echo "FAIL making the broken files"; exit 1; }
import shutil, sys, h5py
W = sys.argv[1]
def vec_rows(f, k):
    v = f[k][:-1]; del f[k]; f[k] = v
def two_cols(f, k):
    v = f[k][:, :2]; del f[k]; f[k] = v
def attr(g, k, v):
    if v is None: del g.attrs[k]
    else: g.attrs[k] = v
edits = {
    "nomass": lambda f: f.__delitem__("PartType0/Masses"),
    "rows": lambda f: vec_rows(f, "PartType0/Velocities"),
    "cols": lambda f: two_cols(f, "PartType0/Coordinates"),
    "dupid": lambda f: f["PartType0/ParticleIDs"].__setitem__(5, f["PartType0/ParticleIDs"][200]),
    "gapid": lambda f: f["PartType0/ParticleIDs"].__setitem__(5, 100000),
    "nobox": lambda f: attr(f["Header"], "BoxSize", None),
    "negmass": lambda f: f["PartType0/Masses"].__setitem__(7, -1.0),
    "entropy": lambda f: attr(f["Header"], "Flag_Entropy_ICs", 1),
    "openbox": lambda f: attr(f["RuntimePars"], "PeriodicBoundariesOn", 0),
    "numpart": lambda f: attr(f["Header"], "NumPart_Total", [100, 0, 0, 0, 0, 0]),
    "noB": lambda f: f.__delitem__("PartType0/MagneticFluxDensities"),
}
for name, edit in edits.items():
    shutil.copy(W + "/ot.h5", f"{W}/{name}.h5")
    with h5py.File(f"{W}/{name}.h5", "r+") as f:
        edit(f)
PY
  expect() { # expect TEXT NP command...: non-zero exit, one line naming TEXT
    local text=$1 np=$2; shift 2
    if on $np "$@" < /dev/null > $W/o 2>&1; then echo "FAIL exit 0 for: $*"; fail=1; return; fi
    local line; line=$(grep -m1 "spmhd: error:" $W/o)
    if [[ "$line" == *"$text"* ]]; then echo "ok   $line"; else echo "FAIL no '$text' in: $line"; cat $W/o; fail=1; fi
  }
  R="-t_final 0.1 -output_dir $W/x"
  # NP FILE MESSAGE: -setup file -ic_file FILE.h5 on NP ranks fails with "-ic_file FILE.h5: MESSAGE".
  while read -r np name text; do
    expect "-ic_file $W/$name.h5: $text" $np $BIN -setup file -ic_file $W/$name.h5 $R
  done <<'TABLE'
1 nomass dataset /PartType0/Masses is missing
1 rows dataset /PartType0/Velocities has 255 rows
1 cols dataset /PartType0/Coordinates has 2 columns (expected 3)
2 dupid dataset /PartType0/ParticleIDs holds duplicates
2 gapid dataset /PartType0/ParticleIDs do not form one contiguous range
1 nobox /Header attribute BoxSize is missing
2 negmass dataset /PartType0/Masses is out of range
1 entropy /Header attribute Flag_Entropy_ICs is set
1 openbox /RuntimePars attribute PeriodicBoundariesOn is 0
1 numpart dataset /PartType0/Coordinates has 256 rows but /Header attribute NumPart_Total says 100
1 noB -mhd_formulation b needs the magnetic field (dataset /PartType0/MagneticFluxDensities)
TABLE
  expect "-ic_file $W/missing.h5 cannot be opened" 1 $BIN -setup file -ic_file $W/missing.h5 $R
  expect "give -t_final" 1 $BIN -setup file -ic_file $W/ot.h5 -output_dir $W/x
  expect "-setup file needs -ic_file" 1 $BIN -setup file -t_final 0.1 -output_dir $W/x
  expect "-setup caller: no particles were handed over" 1 $BIN -setup caller -output_dir $W/x
  # The same file without the field runs as hydrodynamics with -mhd 0.
  run $BIN -setup file -ic_file $W/noB.h5 -mhd 0 -t_final 0.01 -output_dir $W/h -quiet
  echo "ok   hydro run from the file without MagneticFluxDensities (-mhd 0)"
  ;;
xdmf)
  # check DIR: snapshots.xmf holds exactly the snapshots of DIR, in order, each with its time and
  # its own HDF5 file; prints the entries' times.
  check() {
    local d=$1 times=""
    for f in $(ls $d | grep -E '^snap_[0-9]+\.h5$'); do times="$times ${f%.h5}=$($CMP time $d/$f)"; done
    $PY - "$d" $times <<'PY' || fail=1
import sys, xml.etree.ElementTree as ET
d, want = sys.argv[1], dict(a.split("=") for a in sys.argv[2:])
coll = ET.parse(d + "/snapshots.xmf").getroot().find("Domain/Grid")
assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal", "not a temporal collection"
grids = coll.findall("Grid")
names = [g.get("Name") for g in grids]
ok = names == sorted(want, key=lambda n: int(n[5:]))
for g in grids:
    files = {item.text.split(":")[0] for item in g.iter("DataItem")}
    ok &= files == {g.get("Name") + ".h5"} and float(g.find("Time").get("Value")) == float(want.get(g.get("Name"), "nan"))
print(("ok  " if ok else "FAIL"), d + "/snapshots.xmf:", len(grids), "entries for", len(want), "snapshots, times",
      " ".join(g.find("Time").get("Value")[:8] for g in grids))
sys.exit(0 if ok else 1)
PY
  }
  C="-setup orszag_tang -nx 16 -t_final 0.03 -output_dt 0.01 -quiet"
  # Stopped by -max_steps, then restarted from its last snapshot: the series covers both parts.
  run $MPI -n 2 $BIN $C -max_steps 3 -output_dir $W/b
  check $W/b
  last=$(ls $W/b | grep -E '^snap_[0-9]+\.h5$' | tail -1)
  run $MPI -n 2 $BIN $C -output_dir $W/b -restart $W/b/$last
  check $W/b
  # A snapshot removed: the next one written leaves it out.
  rm $W/b/snap_00001.h5
  run $MPI -n 2 $BIN $C -output_dir $W/b -restart $W/b/snap_00002.h5
  check $W/b
  ;;
*) echo "unknown test $T"; exit 2 ;;
esac
exit $fail
