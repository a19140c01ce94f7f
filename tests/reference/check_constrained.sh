#!/usr/bin/env bash
# ctest "numpy_reference_constrained": the constrained update (docs/definition.md §14) of the C tool
# against the numpy reference eilc_ref.py, which solves each update's QP densely with Clarabel
# (an interior-point solver from PyPI, stopping tolerances 1e-12):
#   1. eilc, both solvers, reproduces the checked-in CSVs (written by eilc_ref.py) to RTOL, and the
#      two solvers agree with each other to 1e-8;
#   2. eilc_ref.py, run live, reproduces the same CSVs to RTOL and finds every kind of bound each
#      case has active in some iteration (its `eilc_ref qp:` lines);
#   3. infeasible bounds: eilc (both solvers) and eilc_ref.py refuse them (exit 1) and name the same
#      first sample t at which the bounds of the samples 0..t cannot all be met;
# and both tools refuse (or accept) the same variants of the bounds' keys.
# RTOL = 1e-8: with Clarabel's tolerances at 1e-12 eilc and the reference differ by at most
# 3.6e-10 relative on these rows, and the difference shrinks with Clarabel's tolerance (2.7e-8 at
# 1e-10, 7.6e-11 at 1e-13): it is the interior point's stopping error, not a disagreement
# (tests/reference/README.md).
# Clarabel comes from the virtual environment of tools/pyenv.sh (made with pip on first use):
# without the package registry this test fails, it does not pass.
#   check_constrained.sh EILC_BINARY PYENV_DIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
eilc=$1
py=$("$here/../../tools/python.sh") # numpy and PyYAML: compare_csv.py, the checks below
rtol=1e-8
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# config | case:kinds of bound that must be active in some iteration
configs=(
  "ref_joint_constrained|u_bounds:u rate:du output:z all:u,du,z"
  "ref_lti_constrained|u_bounds:u rate:du output:z all:u,du,z all_q:u,z"
)

# 1. eilc against the checked-in reference CSVs; the solvers against each other
for entry in "${configs[@]}"; do
  name=${entry%%|*}
  for solver in lifted riccati; do
    "$eilc" run "$here/$name.yaml" --set ilc.solver=$solver -q -o "$tmp/$name.$solver.csv"
    echo -n "$name, eilc $solver against the reference: "
    "$py" "$here/compare_csv.py" "$tmp/$name.$solver.csv" "$here/$name.csv" --rtol $rtol
  done
  echo -n "$name, eilc lifted against riccati: "
  "$py" "$here/compare_csv.py" "$tmp/$name.lifted.csv" "$tmp/$name.riccati.csv" --rtol 1e-8
done

# 2. the reference live, with Clarabel. The venv has no PyYAML: eilc_ref.py finds the one of
# tools/python.sh's interpreter through a folder that holds only that package (numpy stays the
# venv's; a C extension built for another Python falls back to PyYAML's pure-Python loader).
qpy=$("$here/../../tools/pyenv.sh" "$2")
mkdir "$tmp/pylib"
ln -s "$("$py" -c 'import os, yaml; print(os.path.dirname(yaml.__file__))')" "$tmp/pylib/yaml"
ref() { PYTHONPATH="$tmp/pylib" "$qpy" "$here/eilc_ref.py" "$@"; }
for entry in "${configs[@]}"; do
  name=${entry%%|*}
  ref "$here/$name.yaml" -o "$tmp/$name.ref.csv" 2>"$tmp/$name.qp.log" || { cat "$tmp/$name.qp.log"; exit 1; }
  echo -n "$name, eilc_ref.py (Clarabel) live against its checked-in CSV: "
  "$py" "$here/compare_csv.py" "$tmp/$name.ref.csv" "$here/$name.csv" --rtol $rtol
  "$py" - "$tmp/$name.qp.log" "${entry#*|}" <<'EOF'
import re, sys
log, expect = open(sys.argv[1]).read(), sys.argv[2].split()
seen = {}
pat = r"eilc_ref qp: case '([^']*)', run \d+, iteration \d+: Solved .* active rows u (\d+), du (\d+), z (\d+)"
for case, *counts in re.findall(pat, log):
    s = seen.setdefault(case, [0, 0, 0])
    for i, c in enumerate(counts):
        s[i] = max(s[i], int(c))
bad = []
for item in expect:
    case, kinds = item.split(":")
    for kind in kinds.split(","):
        if seen.get(case, [0, 0, 0])[("u", "du", "z").index(kind)] == 0:
            bad.append("%s: no %s bound active in any iteration" % (case, kind))
for case, (a, b, c) in sorted(seen.items()):
    print("  %-10s most active rows in one iteration: u %d, du %d, z %d" % (case, a, b, c))
if bad:
    sys.exit("check_constrained: " + "; ".join(bad))
EOF
done

# The bounds' key rules (docs/definition.md §14.1): variants of ref_lti_constrained.yaml that
# both tools refuse (2) or accept (0) alike (key_verdicts.sh).
# shellcheck source=key_verdicts.sh
. "$here/key_verdicts.sh"
key_verdicts ref "$eilc" "$here/ref_lti_constrained.yaml" \
  "2|cases[0].constraints={u_max: 1, umax: 2}" "2|cases[0].constraints={u_min: 1, u_max: 0}" \
  "2|cases[0].constraints={u_min: [0, 1], u_max: [2, 0.5]}" "2|cases[0].constraints={du_max: 0}" \
  "2|cases[0].constraints={du_max: [1, -1]}" "2|cases[0].constraints={u_min: [1, 2, 3]}" \
  "2|cases[0].constraints={z_max: [1]}" "2|cases[0].constraints={u_max: .inf}" \
  "2|cases[0].constraints={z_min: 0.3, z_max: 0.2}" "2|cases[0].constraints=1" \
  "0|cases[0].constraints={}" "0|cases[0].constraints={z_min: -1, z_max: [1, 2]}" \
  "2|ilc.constraints={u_max: 1, u_min: 2}"

# 3. infeasible bounds: refused by both tools at the same first sample
infeasible=(
  "ref_joint_constrained|cases=[{name: infeasible, constraints: {u_min: 0, z_max: 0.005}}]"
  "ref_lti_constrained|cases=[{name: infeasible, constraints: {u_min: -0.01, u_max: 0.01, z_min: 0.2}}]"
)
first_t() { sed -n 's/.*the bounds cannot all be met: t = \([0-9]*\) is the first sample.*/\1/p' "$1" | head -n 1; }
for entry in "${infeasible[@]}"; do
  name=${entry%%|*}
  set_cases=${entry#*|}
  rc=0
  ref "$here/$name.yaml" --set "$set_cases" --set ilc.iterations=1 -o "$tmp/inf.ref.csv" \
    2>"$tmp/inf.ref.log" || rc=$?
  want=$(first_t "$tmp/inf.ref.log")
  if [ $rc -ne 1 ] || [ -z "$want" ]; then
    cat "$tmp/inf.ref.log"
    echo "check_constrained: $name: eilc_ref.py did not refuse the infeasible bounds (exit $rc)" >&2
    exit 1
  fi
  for solver in lifted riccati; do
    rc=0
    "$eilc" run "$here/$name.yaml" --set "$set_cases" --set ilc.iterations=1 \
      --set ilc.solver=$solver -q -o "$tmp/inf.$solver.csv" 2>"$tmp/inf.$solver.log" || rc=$?
    got=$(first_t "$tmp/inf.$solver.log")
    if [ $rc -ne 1 ] || [ "$got" != "$want" ]; then
      cat "$tmp/inf.$solver.log"
      echo "check_constrained: $name, $solver: exit $rc, first sample '$got'; expected exit 1" \
        "and t = $want (eilc_ref.py)" >&2
      exit 1
    fi
  done
  echo "$name, infeasible bounds: refused by eilc (both solvers) and eilc_ref.py at t = $want"
done
