#!/usr/bin/env bash
# Explicit against implicit time stepping of resistive SPMHD (issue: the explicit-vs-implicit study).
# Runs options/resistive_diffusion.opts (rotating sine field, exact solution B(0) exp(-eta k^2 t))
# to one e-folding for each eta, once with the explicit Ohmic term (dt limited by C h^2/eta) and
# once per implicit scheme, and writes a table of steps, RHS evaluations, linear iterations,
# wall time and the error against the exact solution (CSV + Markdown), plus a PNG plot of wall time
# and error against eta when python3-matplotlib is installed (scripts/install-deps.sh).
#
# usage: examples/resistive_study.sh [-o DIR] [-n RANKS] [-b BUILD] [-s "SCHEMES"] [-e "ETA ..."] [-- extra spmhd options]
#   SCHEMES: any of explicit cn be arkimex arkode_imex (default "explicit cn arkimex arkode_imex")
#   ETA:     resistivities (default "0.01 0.05 0.2 0.5 1.46"; at nx 64 the explicit diffusive step is
#            100 times below the Courant step at eta = 1.46)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=out/resistive_study; np=1; build=$here/build
schemes="explicit cn arkimex arkode_imex"; etas="0.01 0.05 0.2 0.5 1.46"
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
while [ $# -gt 0 ]; do
  case $1 in
    -o) out=$2; shift 2 ;;
    -n) np=$2; shift 2 ;;
    -b) build=$2; shift 2 ;;
    -s) schemes=$2; shift 2 ;;
    -e) etas=$2; shift 2 ;;
    -h|--help) usage 0 ;;
    --) shift; break ;;
    *) echo "resistive_study: unknown argument '$1'" >&2; usage 1 ;;
  esac
done
extra=("$@")
bin=$build/bin/spmhd
[ -x "$bin" ] || { echo "resistive_study: $bin not found (build first, or give -b BUILD)" >&2; exit 1; }
mkdir -p "$out"
csv=$out/study.csv; md=$out/study.md
echo "eta,scheme,steps,rhs_evals,implicit_solves,linear_iterations,wall_s,dt_over_explicit_limit,error_L2" > "$csv"
k=$(awk 'BEGIN{printf "%.16g", 8*atan2(1,1)}')   # -diffusion_k of the options file (2 pi)
for eta in $etas; do
  tf=$(awk -v e="$eta" -v k="$k" 'BEGIN{printf "%.12g", 1/(e*k*k)}')   # one e-folding
  for s in $schemes; do
    case $s in
      explicit) o="" ;;
      cn) o="-mhd_eta_implicit -mhd_eta_split cn" ;;
      be) o="-mhd_eta_implicit -mhd_eta_split be" ;;
      arkimex) o="-mhd_eta_implicit -ts_type arkimex" ;;
      arkode_imex) o="-integrator arkode -arkode_mode imex -arkode_fixed_step" ;;
      *) echo "resistive_study: unknown scheme '$s'" >&2; exit 1 ;;
    esac
    log=$out/run_${eta}_$s.log
    # shellcheck disable=SC2086
    if ! mpiexec --allow-run-as-root --oversubscribe -n "$np" "$bin" -options_file "$here/options/resistive_diffusion.opts" \
         -mhd_eta "$eta" -t_final "$tf" -output_dt 0 -output_dir "$out/run_${eta}_$s" -quiet $o "${extra[@]}" > "$log" 2>&1; then
      echo "resistive_study: run eta=$eta scheme=$s failed: $(grep -m1 error "$log" || tail -1 "$log")" >&2
      echo "$eta,$s,failed,,,,,," >> "$csv"; continue
    fi
    awk -v eta="$eta" -v s="$s" '
      /^run summary:/ {steps=$3; rhs=$5; solves=$8; lin=$12; wall=$15}
      /times the limit/ {r=$(NF-3); gsub(/\(/,"",r)}
      /B error against the exact/ {err=$NF}
      END {printf "%s,%s,%s,%s,%s,%s,%s,%s,%s\n", eta, s, steps, rhs, solves, lin, wall, r, err}' "$log" >> "$csv"
    tail -1 "$csv"
  done
done
# Markdown table with the speed-up of each implicit scheme over the explicit run at the same eta.
awk -F, 'NR==1{print "| eta | scheme | steps | RHS evals | implicit solves | linear its | wall [s] | dt / explicit limit | L2 error of B | speed-up vs explicit |";
                print "|---|---|---|---|---|---|---|---|---|---|"; next}
         {if ($2=="explicit") ex[$1]=$7; sp=(ex[$1]>0 && $7>0) ? sprintf("%.1f", ex[$1]/$7) : "-";
          printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", $1,$2,$3,$4,$5,$6,$7,$8,$9,sp}' "$csv" > "$md"
cat "$md"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 - "$csv" "$out/study.png" <<'PY'
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["steps"] not in ("failed", "")]
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for s in dict.fromkeys(r["scheme"] for r in rows):
    rs = [r for r in rows if r["scheme"] == s]
    eta = [float(r["eta"]) for r in rs]
    ax[0].loglog(eta, [float(r["wall_s"]) for r in rs], "o-", label=s)
    ax[1].loglog(eta, [float(r["error_L2"]) for r in rs], "o-", label=s)
ax[0].set(xlabel="eta", ylabel="wall time [s]", title="cost to one e-folding")
ax[1].set(xlabel="eta", ylabel="relative L2 error of B", title="error against exact decay")
ax[0].legend(); fig.tight_layout(); fig.savefig(sys.argv[2], dpi=120)
print("wrote", sys.argv[2])
PY
else
  echo "resistive_study: python3-matplotlib not installed; no PNG (scripts/install-deps.sh installs it)"
fi
echo "wrote $csv and $md"
