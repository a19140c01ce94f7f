#!/bin/sh
# Every array sized by the plant's real dimensions (issue 24): LTI plants of nu, nz = 1, 8, 9,
# 32 (and mixed sizes, and 64 = the largest an LTI plant may have) through eilc run (covariance
# and identity weights, both solvers; for nz = 9 and 32 also ukf, the RTS smoother and the
# stationary KF, and for 9 a particle filter with ilc.weight_floor), eilc analyze, eilc simulate and eilc step --report. Every
# command must exit 0 with finite numbers, and the lifted and Riccati solvers' rows must agree
# to 1e-8 relative (compare_csv.py). Under the sanitizer build (tools/test.sh --sanitize) any
# memory error ends a command with a non-zero status, so it fails here too.
# With PLUGIN (the chain of tests/plugins/chain.c: nx = ny = nz = nu = 32, ntau = nw = 16, the
# largest a plugin may have) the same for a plugin plant with the EKF, and eilc check-model.
# usage: sizes.sh EILC [PLUGIN]
set -eu
eilc=$1
plugin=${2:-}
case $plugin in "" | /*) ;; *) plugin=$(pwd)/$plugin ;; esac
here=$(cd "$(dirname "$0")" && pwd)
py=$("$here/../../tools/python.sh")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL ($tag): $*" >&2; exit 1; }
export OPENBLAS_NUM_THREADS=1

# a file holds no nan or inf (as any printf writes them)
finite() { ! grep -qiE '(^|[^a-z_])[-+]?(nan|inf)([^a-z_]|$)' "$1"; }

# eilc run of $cfg with the given --set arguments: exit 0, 13 finite rows (4 cases, k = 0..2),
# and the Riccati rows equal to the lifted ones to 1e-8 for either weighting
run_cases() {
    "$eilc" run "$cfg" -q -j 1 -o "$dir/run.csv" "$@" 2>"$dir/err" || { cat "$dir/err" >&2; fail "eilc run $*"; }
    finite "$dir/run.csv" || fail "eilc run $* wrote a non-finite number"
    rows=$(grep -vc "^#" "$dir/run.csv")
    [ "$rows" -eq 13 ] || fail "eilc run $* wrote $rows lines, not 13"
    for w in cov id; do
        awk -F, -v c="${w}_lifted" 'NR == 1 || $1 == c' "$dir/run.csv" | sed "s/^${w}_lifted,/x,/" >"$dir/l.csv"
        awk -F, -v c="${w}_riccati" 'NR == 1 || $1 == c' "$dir/run.csv" | sed "s/^${w}_riccati,/x,/" >"$dir/r.csv"
        "$py" "$here/../reference/compare_csv.py" "$dir/r.csv" "$dir/l.csv" --rtol 1e-8 >"$dir/cmp" 2>&1 ||
            { cat "$dir/cmp" >&2; fail "eilc run $*, $w weights: the Riccati and lifted rows differ"; }
    done
}

# eilc analyze, eilc simulate and eilc step --report (every case) of $cfg: exit 0, finite, and
# both solvers' next input u_1 the same to 1e-8
analyze_and_step() {
    "$eilc" analyze "$cfg" >"$dir/an.out" 2>"$dir/err" || { cat "$dir/err" >&2; fail "eilc analyze"; }
    finite "$dir/an.out" || fail "eilc analyze printed a non-finite number"
    "$eilc" simulate "$cfg" -o "$dir/trial.csv" --truth "$dir/truth.csv" 2>"$dir/err" ||
        { cat "$dir/err" >&2; fail "eilc simulate"; }
    finite "$dir/trial.csv" || fail "eilc simulate wrote a non-finite number"
    for c in cov_lifted cov_riccati id_lifted id_riccati; do
        "$eilc" step "$cfg" --case "$c" --trial "$dir/trial.csv" -o "$dir/u1_$c.csv" \
            --report "$dir/step_$c.yaml" 2>"$dir/err" || { cat "$dir/err" >&2; fail "eilc step --case $c"; }
        finite "$dir/u1_$c.csv" && finite "$dir/step_$c.yaml" || fail "eilc step --case $c: a non-finite number"
    done
    # the next input by both solvers: the same to 1e-8
    for w in cov id; do
        "$py" - "$dir/u1_${w}_lifted.csv" "$dir/u1_${w}_riccati.csv" <<'PY' || fail "step, $w weights: the solvers' u_1 differ"
import sys
import numpy as np
a = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1)
b = np.loadtxt(sys.argv[2], delimiter=",", skiprows=1)
assert a.shape == b.shape and np.all(np.isfinite(a)), (a.shape, b.shape)
d = np.max(np.abs(a - b)) / max(np.max(np.abs(a)), 1e-300)
if d > 1e-8:
    sys.exit("relative difference %.3g" % d)
PY
    done
}

# nx nu nz N
for sz in "1 1 1 40" "8 8 8 40" "9 9 9 40" "32 32 32 30" "9 9 1 40" "9 1 9 40" "33 32 8 30" \
          "33 8 32 30" "10 1 9 40" "64 64 64 20"; do
    set -- $sz
    tag="nx=$1 nu=$2 nz=$3 N=$4"
    cfg=$dir/lti_$1_$2_$3.yaml
    "$py" "$here/gen_lti.py" "$1" "$2" "$3" "$4" "$cfg"
    run_cases
    # the other estimators on sizes past 8 (the particle filter needs a floor under its
    # covariance in 9 dimensions: its weights degenerate on the first measurement)
    case $3 in
    9 | 32)
        for v in estimator.type=ukf estimator.smoother=rts estimator.type=stationary_kf; do
            run_cases --set "$v"
        done
        ;;
    esac
    if [ "$1 $2 $3" = "9 9 9" ]; then
        run_cases --set estimator.type=pf --set estimator.particles=200 --set ilc.weight_floor=1e-3
    fi
    analyze_and_step
    echo "ok: $tag: run (4 cases; other estimators for nz = 9, 32), analyze, simulate, step"
done

if [ -n "$plugin" ]; then
    tag="plugin chain nx=32 nu=nz=32 ntau=16 N=30"
    cfg=$dir/chain.yaml
    "$py" "$here/gen_chain.py" "$plugin" 30 "$cfg"
    "$eilc" check-model "$cfg" >"$dir/check" 2>&1 || { cat "$dir/check" >&2; fail "eilc check-model"; }
    run_cases
    run_cases --set estimator.type=ukf
    analyze_and_step
    echo "ok: $tag: check-model, run (ekf, ukf), analyze, simulate, step"
fi
