# Helpers of the case scripts (cases.sh and the scripts in their own files; source it after setting NAME):
# a scratch directory W removed on exit, MPI, fail, check, run, absrel and absdiff.
MPI="mpiexec --allow-run-as-root --oversubscribe"
W=$(mktemp -d /tmp/spmhd-test-$NAME.XXXXXX); trap 'rm -rf "$W"' EXIT
fail=0
check() { # check NAME VALUE OP LIMIT   (awk comparison, prints the number)
  if awk -v v="$2" -v l="$4" "BEGIN{exit !(v $3 l)}"; then echo "ok   $1 = $2 ($3 $4)"; else echo "FAIL $1 = $2 (want $3 $4)"; fail=1; fi
}
run() { "$@" > "$W/log" 2>&1 || { echo "FAIL command: $*"; cat "$W/log"; exit 1; }; }
absrel() { awk -v a="$1" -v b="$2" 'BEGIN{d=a/b-1; print d<0?-d:d}'; }  # |a/b - 1|
absdiff() { awk -v a="$1" -v b="$2" 'BEGIN{d=a-b; print d<0?-d:d}'; }  # |a - b|
