#!/bin/sh
# A particle filter's collapsing covariance (issue 24), tests/configs/pf_collapse.yaml:
#  1. without a floor both solvers stop (exit 1) with the same diagnosis: the covariance's name,
#     the sample t where it is smallest, its value, its value at t = 0 and the decades the
#     weights span (>= 8), and what to do (ilc.weight_floor); neither blames Wu + lambda
#     (Wu + lambda = 0.11 > 0). The numbers are checked against var_z of the traces of the same
#     trial (iteration 0 does not depend on the floor), to the 3 digits printed.
#  2. --set ilc.weight_floor=1e-6 runs (exit 0), finite, and both solvers agree to 1e-8.
#  3. a failing run keeps the completed ones: runs 4..5 with 20 particles and the lifted solver,
#     where run 4 completes and run 5 fails: exit 1 with run 4's rows in the CSV, equal to those
#     of run 4 alone.
# usage: collapse.sh EILC
set -eu
eilc=$1
here=$(cd "$(dirname "$0")" && pwd)
cfg=$here/../configs/pf_collapse.yaml
py=$("$here/../../tools/python.sh")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
export OPENBLAS_NUM_THREADS=1

# 1. the diagnosis, by both solvers
for s in lifted riccati; do
    st=0
    "$eilc" run "$cfg" -q -j 1 --set ilc.solver=$s -o "$dir/$s.csv" 2>"$dir/$s.err" || st=$?
    [ "$st" -eq 1 ] || { cat "$dir/$s.err" >&2; fail "$s without a floor: exit $st, not 1"; }
    grep -q "Wu + lambda must be > 0" "$dir/$s.err" && fail "$s blames Wu + lambda: $(cat "$dir/$s.err")"
    grep -q "ilc.weight_floor" "$dir/$s.err" || fail "$s: no advice: $(cat "$dir/$s.err")"
    sed -n "s/.*the estimator's covariance of z, \(.*\), falls to \([^ ]*\) at t = \([0-9]*\) (\([^ ]*\) at t = 0): the weights Sigma_e^-1 span \([0-9]*\) decades.*/\1;\2;\3;\4;\5/p" \
        "$dir/$s.err" >"$dir/$s.diag"
    [ -s "$dir/$s.diag" ] || fail "$s: the message does not name the covariance, t and the span: $(cat "$dir/$s.err")"
done
cmp -s "$dir/lifted.diag" "$dir/riccati.diag" ||
    fail "the solvers' diagnoses differ: $(cat "$dir/lifted.diag") / $(cat "$dir/riccati.diag")"

# 2. with a floor: both solvers run, finite, agree; the traces of iteration 0 give var_z
for s in lifted riccati; do
    "$eilc" run "$cfg" -q -j 1 --set ilc.solver=$s --set ilc.weight_floor=1e-6 \
        --set "output.trajectories=$dir/traj_$s.csv" -o "$dir/floor_$s.csv" 2>"$dir/err" ||
        { cat "$dir/err" >&2; fail "$s with weight_floor 1e-6 failed"; }
    grep -qiE '(^|[^a-z_])[-+]?(nan|inf)([^a-z_]|$)' "$dir/floor_$s.csv" && fail "$s: a non-finite number"
done
"$py" "$here/../reference/compare_csv.py" "$dir/floor_riccati.csv" "$dir/floor_lifted.csv" --rtol 1e-8 ||
    fail "with a floor the solvers differ"
"$py" - "$dir/traj_lifted.csv" "$dir/lifted.diag" <<'PY' || fail "the diagnosis does not match the trial's var_z"
import csv, math, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["iteration"] == "0"]
var = [float(r["var_z"]) for r in rows]
name, vmin, tmin, v0, decades = open(sys.argv[2]).read().strip().split(";")
t = min(range(len(var)), key=lambda i: var[i])
want = (t, "%.3g" % var[t], "%.3g" % var[0], "%.0f" % math.log10(max(var) / var[t]))
got = (int(tmin), vmin, v0, decades)
print("diagnosis: %s falls to %s at t = %s (%s at t = 0), %s decades; the trace: %s" % (name, vmin, tmin, v0, decades, want))
if got != want:
    sys.exit("message %s, trace %s" % (got, want))
if not float(decades) >= 8:
    sys.exit("a span of %s decades is not a collapse" % decades)
PY

# 3. the completed runs are kept
st=0
"$eilc" run "$cfg" -q -j 1 --runs 4:6 --set ilc.solver=lifted --set estimator.particles=20 -o "$dir/r36.csv" 2>"$dir/err" || st=$?
[ "$st" -eq 1 ] || fail "runs 4..5: exit $st, not 1"
"$eilc" run "$cfg" -q -j 1 --runs 4:5 --set ilc.solver=lifted --set estimator.particles=20 -o "$dir/r3.csv" 2>"$dir/err" || fail "run 4 alone failed: $(cat "$dir/err")"
grep -v '^#' "$dir/r36.csv" >"$dir/a"
grep -v '^#' "$dir/r3.csv" >"$dir/b"
[ "$(wc -l <"$dir/a")" -eq 4 ] || fail "runs 4..5 kept $(($(wc -l <"$dir/a") - 1)) rows, not run 4's 3"
cmp -s "$dir/a" "$dir/b" || fail "the rows of run 4 differ from run 4's alone"
grep -q '^# incomplete' "$dir/r36.effective.yaml" ||
  fail "the effective file of runs 4..5 does not say the CSV is incomplete"
echo "ok: both solvers: $(cat "$dir/lifted.diag"); weight_floor 1e-6 runs; run 4 kept when run 5 fails"
