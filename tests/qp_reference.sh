#!/usr/bin/env bash
# The constrained ILC update against Clarabel and OSQP (tests/qp_reference.py): qp_dump writes
# the problems and both solvers' answers, the script solves each problem again.
#   qp_reference.sh QP_DUMP PYENV_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dump=$1
py=$("$here/../tools/pyenv.sh" "$2")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$dump" "$dir" >"$dir/dump.log" 2>&1 || { cat "$dir/dump.log"; exit 1; }
"$py" "$here/qp_reference.py" "$dir"
