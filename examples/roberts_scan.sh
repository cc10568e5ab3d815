#!/usr/bin/env bash
# Growth-rate scan of the Roberts flow dynamo (options/roberts_flow.opts) over k_z and Rm:
# runs spmhd for every pair, reads the fitted growth rate of E_mag from the line
# "growth rate of E_mag: s = ..." and the independent reference rate 2 Re s of the leading
# eigenvalue of the induction operator (BUILD/bin/roberts-reference, Fourier-Galerkin), and writes
# DIR/growth_rates.csv, DIR/growth_rates.md and, when python3 with matplotlib is installed,
# DIR/growth_rates.png (SPH points and the reference curve against k_z, one colour per Rm, like
# Charbonneau 2013, fig. 2.16; E_mag grows at twice the rate of the field).
#
#   examples/roberts_scan.sh [-b BUILD] [-o DIR] [-n NP] [-k "KZ ..."] [-r "RM ..."] [-- extra spmhd options]
# defaults: BUILD=build, DIR=out/roberts_scan, NP=2, k_z = 0.25 0.5 1 1.5 2, Rm = 2 5 10.
# Each run is the shipped case (nx 20, t_final 30: about 40 s at k_z = 0.5 on 2 cores, longer at
# small k_z, whose box is taller); `-- -nx 12 -t_final 20` scans 7 to 10 times faster, with the
# nx-12 errors of the README's table (11% at k_z = 0.8).
# Rm = U0/(eta k): eta = U0/(Rm k) with -roberts_u0 U0, -roberts_k k (1, 1 unless given after --).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
BUILD=build; DIR=out/roberts_scan; NP=2; KZ="0.25 0.5 1 1.5 2"; RM="2 5 10"
while [ $# -gt 0 ]; do
  case $1 in
    -b) BUILD=$2; shift 2;; -o) DIR=$2; shift 2;; -n) NP=$2; shift 2;;
    -k) KZ=$2; shift 2;; -r) RM=$2; shift 2;; --) shift; break;;
    *) echo "roberts_scan.sh: unknown argument $1" >&2; exit 2;;
  esac
done
EXTRA=("$@")
U0=1; K=1
for ((i = 0; i < ${#EXTRA[@]}; ++i)); do
  [ "${EXTRA[$i]}" = -roberts_u0 ] && U0=${EXTRA[$((i + 1))]}
  [ "${EXTRA[$i]}" = -roberts_k ] && K=${EXTRA[$((i + 1))]}
done
mkdir -p "$DIR"
csv=$DIR/growth_rates.csv
echo "Rm,kz,eta,s,s_ref" > "$csv"
REF=$BUILD/bin/roberts-reference
refrate() { "$REF" -u0 "$U0" -k "$K" -rm "$1" -kz "$2" | sed -n 's/.*E_mag growth rate: \([^ ]*\).*/\1/p'; }
for rm in $RM; do
  eta=$(awk -v u=$U0 -v r=$rm -v k=$K 'BEGIN{printf "%.10g", u/(r*k)}')
  for kz in $KZ; do
    run=$DIR/Rm${rm}_kz${kz}
    mpiexec --allow-run-as-root -n "$NP" "$BUILD/bin/spmhd" -options_file "$here/../options/roberts_flow.opts" \
      -roberts_kz "$kz" -mhd_eta "$eta" -output_dir "$run" -quiet "${EXTRA[@]}" > "$run.log" 2>&1 ||
      { echo "roberts_scan.sh: run Rm=$rm k_z=$kz failed, see $run.log" >&2; exit 1; }
    s=$(sed -n 's/^growth rate of E_mag: s = \([^ ]*\).*/\1/p' "$run.log")
    [ -n "$s" ] || { echo "roberts_scan.sh: no growth rate in $run.log" >&2; exit 1; }
    sref=$(refrate "$rm" "$kz")
    echo "$rm,$kz,$eta,$s,$sref" >> "$csv"
    echo "Rm = $rm  k_z = $kz  eta = $eta  s = $s  reference $sref"
  done
done
md=$DIR/growth_rates.md
{
  echo "| Rm | k_z | eta | growth rate of E_mag s (SPH) | reference | SPH / reference - 1 |"
  echo "| ---: | ---: | ---: | ---: | ---: | ---: |"
  tail -n +2 "$csv" | awk -F, '{printf "| %s | %s | %s | %s | %.5f | %+.1f%% |\n", $1, $2, $3, $4, $5, 100 * ($4 / $5 - 1)}'
} > "$md"
# The reference curve on a fine k_z grid for each Rm (one roberts-reference run per Rm).
curve=$DIR/reference_curve.csv
echo "Rm,kz,s_ref" > "$curve"
kmax=$(echo $KZ | tr ' ' '\n' | sort -g | tail -1)
grid=$(awk -v m=$kmax 'BEGIN{n=30; for(i=1;i<=n;++i) printf "%s%.4g", (i>1?",":""), 1.1*m*i/n}')
for rm in $RM; do
  "$REF" -u0 "$U0" -k "$K" -rm "$rm" -kz "$grid" | sed -n "s/.*E_mag growth rate: \([^ ]*\)  (k_z = \([^,]*\),.*/$rm,\2,\1/p" >> "$curve"
done
echo "wrote $csv, $md and $curve"
# Debian's interpreter first (scripts/install-deps.sh installs matplotlib for it).
py=$(command -v /usr/bin/python3 || command -v python3 || true)
if [ -n "$py" ] && "$py" -c "import matplotlib" 2> /dev/null; then
  "$py" - "$csv" "$curve" "$DIR/growth_rates.png" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = list(csv.DictReader(open(sys.argv[1])))
ref = list(csv.DictReader(open(sys.argv[2])))
fig, ax = plt.subplots(figsize=(6, 4))
for c, rm in enumerate(sorted({r["Rm"] for r in rows}, key=float)):
    col = f"C{c}"
    line = sorted((float(r["kz"]), float(r["s_ref"])) for r in ref if r["Rm"] == rm)
    ax.plot([p[0] for p in line], [p[1] for p in line], "-", color=col, lw=1, label=f"reference, Rm = {rm}")
    pts = sorted((float(r["kz"]), float(r["s"])) for r in rows if r["Rm"] == rm)
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", color=col, label=f"SPH, Rm = {rm}")
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("k_z / k")
ax.set_ylabel("growth rate of E_mag (U0 k)")
ax.set_title("Roberts flow dynamo: SPH against the Fourier-Galerkin reference")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(sys.argv[3], dpi=120)
PY
  echo "wrote $DIR/growth_rates.png"
else
  echo "python3-matplotlib not installed: no plot"
fi
