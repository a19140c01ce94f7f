#!/usr/bin/env bash
# Install the Debian packages eilc needs, if they are missing (fresh machine or CI).
#   tools/deps.sh          build, test and plot: compiler, CMake, LAPACKE + OpenBLAS, libyaml,
#                          cmocka, Python 3 with numpy, PyYAML, matplotlib, pandas (a test
#                          reads OUT.csv with a plain pandas.read_csv) and SciPy (the chi-square
#                          quantiles a test compares the NIS report with), GNU parallel
#                          and GNU time (tests and benchmark)
#   tools/deps.sh --dev    also clang (fuzzing), valgrind, hyperfine
#   tools/deps.sh --qp     also Python's venv module, for tools/pyenv.sh (Clarabel and OSQP
#                          from PyPI for the constrained update's reference test and benchmark)
# Runs apt-get as root, or through sudo when not root. Does nothing when all are installed.
set -euo pipefail

pkgs=(build-essential cmake pkg-config liblapacke-dev libopenblas-dev libyaml-dev libcmocka-dev
      python3 python3-numpy python3-yaml python3-matplotlib python3-pandas python3-scipy parallel
      time)
if [ "${1:-}" = "--dev" ]; then
  pkgs+=(clang libclang-rt-14-dev valgrind hyperfine)
fi
if [ "${1:-}" = "--qp" ]; then
  pkgs+=(python3-venv)
fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

if ! command -v apt-get >/dev/null 2>&1; then
  echo "tools/deps.sh: apt-get not found; install these by hand: ${missing[*]}" >&2
  exit 1
fi
sudo=()
if [ "$(id -u)" -ne 0 ]; then
  sudo=(sudo)
fi
echo "tools/deps.sh: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
# Try without refreshing the package lists first (fast when they are recent), then refresh.
if ! "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" >/tmp/eilc-apt.log 2>&1; then
  "${sudo[@]}" apt-get update -q >>/tmp/eilc-apt.log 2>&1
  if ! "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" >>/tmp/eilc-apt.log 2>&1; then
    tail -20 /tmp/eilc-apt.log >&2
    echo "tools/deps.sh: apt-get install failed (log: /tmp/eilc-apt.log)" >&2
    exit 1
  fi
fi
