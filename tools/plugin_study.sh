#!/usr/bin/env bash
# The two-link flexible-joint arm as a plugin (docs/plugins.md): builds eilc and the
# example plugins, checks the model's Jacobians, runs configs/plugins/two_link.yaml (20 runs, 50
# iterations, 3 cases; 85 s with 2 jobs on 2 shared cores), plots mean rho_k to
# results/two_link.png and prints mean rho_k +- standard error at k = 1, 5, 10, 20, 50.
#   tools/plugin_study.sh [extra eilc run arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" >/dev/null
build/eilc check-model configs/plugins/two_link.yaml
build/eilc run configs/plugins/two_link.yaml -o results/two_link.csv "$@"
py="$(tools/python.sh)"
"$py" tools/plot_rho.py results/two_link.csv -o results/two_link.png \
  --title "two-link flexible-joint arm (plugin), EKF"
awk -F, 'NR > 1 && $0 !~ /^#/ { k = $1 "|" $3; s[k] += $4; q[k] += $4 * $4; n[k]++ }
  END {
    for (k in s) {
      split(k, a, "|"); it = a[2] + 0
      if (it != 1 && it != 5 && it != 10 && it != 20 && it != 50) continue
      m = s[k] / n[k]; v = q[k] / n[k] - m * m; if (v < 0) v = 0
      printf "%-20s k = %2d: mean rho %.3f %% +- %.3f (%d runs)\n", a[1], it, m, sqrt(v / n[k]), n[k]
    }
  }' results/two_link.csv | sort
