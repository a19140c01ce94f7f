#!/usr/bin/env bash
# ILC on an external machine (issue 12; docs/real-systems.md): K iterations of
#   tools/examples/machine.py (a flexible joint simulated independently of eilc: RK4, parameters
#   a little off, a quantised encoder)  ->  eilc step  ->  machine.py ...
# then eilc evaluate of the machine's truth files, a table of rho_k and the step reports' NIS,
# and a plot of rho_k (matplotlib).
#   tools/hardware_loop.sh [K] [OUTDIR]     (defaults: 10, results/hardware_loop)
# Environment: EILC (default build/eilc), CONFIG (default tools/examples/machine.yaml), DELAY
# (the machine's input delay in samples, passed to both; default 0), CASE (the case to learn with).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
K=${1:-10}
out=${2:-$root/results/hardware_loop}
eilc=${EILC:-$root/build/eilc}
config=${CONFIG:-$root/tools/examples/machine.yaml}
delay=${DELAY:-0}
py=$("$root/tools/python.sh")
[ -x "$eilc" ] || { echo "hardware_loop.sh: $eilc not built (cmake --build build)" >&2; exit 1; }
mkdir -p "$out"
case_args=()
[ -n "${CASE:-}" ] && case_args=(--case "$CASE")

truths=()
input=()
printf '%3s %12s %10s %9s %9s\n' k rmse_est du_norm nis_mean outside
for ((k = 0; k <= K; k++)); do
    "$py" "$root/tools/examples/machine.py" "${input[@]}" --delay "$delay" --iteration "$k" \
        "$out/trial$k.csv" "$out/truth$k.csv"
    "$eilc" step "$config" "${case_args[@]}" --trial "$out/trial$k.csv" --baseline "$out/trial0.csv" \
        --delay "$delay" -o "$out/u$((k + 1)).csv" --report "$out/step$k.yaml" 2>"$out/step$k.err" ||
        { cat "$out/step$k.err" >&2; exit 1; }
    sed -e 's/^eilc: //' "$out/step$k.err" | cut -c1-100 >&2
    "$py" - "$out/step$k.yaml" "$k" <<'PY'
import sys, yaml
r = yaml.safe_load(open(sys.argv[1]))
n = r["nis"] or {}
print("%3s %12.4g %10.3g %9.3f %9.3f" % (sys.argv[2], r["rmse_est"], r["du_norm"],
      n.get("mean", float("nan")), n.get("fraction_outside", float("nan"))))
PY
    truths+=("$out/truth$k.csv")
    input=(--input "$out/u$((k + 1)).csv")
done
"$eilc" evaluate "${truths[@]}" -o "$out/rho.csv"
echo "true rho_k (eilc evaluate of the machine's truth):"
column -s, -t < "$out/rho.csv"
"$py" - "$out/rho.csv" "$out/rho.png" <<'PY'
import sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
fig, ax = plt.subplots(figsize=(5, 3.2))
ax.semilogy(d["k"], d["rho"], "o-")
ax.set_xlabel("ILC iteration k")
ax.set_ylabel(r"true $\rho_k$ [%]")
ax.set_title("eilc step on machine.py (RK4, parameters off, 2^20 counts/rev)", fontsize=8)
ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
PY
echo "wrote $out/rho.csv and $out/rho.png"
