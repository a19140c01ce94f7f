#!/usr/bin/env bash
# Make, once, a Python virtual environment with the PyPI packages that the constrained update's
# reference test and benchmark use (Clarabel and OSQP, independent QP solvers, with numpy and
# scipy), and print the path of its python.
#   tools/pyenv.sh [DIR]      default build/pyenv-qp
# Built from Debian's /usr/bin/python3 (tools/deps.sh --qp installs its venv module) with pip;
# a later call finds it and only prints the path. Needs the package registry on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build/pyenv-qp}
pkgs=("numpy>=1.24,<3" "scipy>=1.10,<2" "clarabel==0.11.1" "osqp==1.1.3")
py="$dir/bin/python"
works() { [ -x "$py" ] && "$py" -c 'import numpy, scipy, clarabel, osqp' >/dev/null 2>&1; }
mkdir -p "$(dirname "$dir")"
exec 9>"$dir.lock"
flock 9 # one builder at a time (parallel ctest)
if ! works; then
  tools/deps.sh --qp >&2
  rm -rf "$dir"
  /usr/bin/python3 -m venv "$dir" >&2
  if ! "$py" -m pip install -q --disable-pip-version-check "${pkgs[@]}" >"$dir.log" 2>&1; then
    tail -20 "$dir.log" >&2
    echo "tools/pyenv.sh: pip could not install ${pkgs[*]} (log: $dir.log)" >&2
    exit 1
  fi
  works || { echo "tools/pyenv.sh: $py cannot import numpy, scipy, clarabel, osqp" >&2; exit 1; }
fi
echo "$py"
