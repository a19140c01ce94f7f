#!/bin/sh
# The offline loop equals eilc run (issue 12): for runs M = 0 and 1 of CONFIG's case CASE, the
# loop  simulate (noise of M, k) -> step -> simulate ...  for k = 0..K writes, byte for byte,
#   - the u_k of eilc run's traces (run 0: output.trajectories holds run 0 only),
#   - rho_k and rmse_k (eilc evaluate of the truth files) and rmse_est_k (step's report) of
#     eilc run's results CSV.
# usage: loop.sh EILC CONFIG CASE K [--set KEY=VALUE]...
set -eu
eilc=$1 config=$2 case=$3 K=$4
shift 4
sets="$*"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL ($config, $case, $sets): $*" >&2; exit 1; }

# shellcheck disable=SC2086
"$eilc" run "$config" -q -j 1 --runs 2 --set ilc.iterations="$K" \
    --set output.trajectories="$dir/traj.csv" -o "$dir/run.csv" $sets
for M in 0 1; do
    input=
    k=0
    truths=
    while [ "$k" -le "$K" ]; do
        # shellcheck disable=SC2086
        "$eilc" simulate "$config" $input --run "$M" --iteration "$k" -o "$dir/trial$k.csv" \
            --truth "$dir/truth$k.csv" $sets
        # shellcheck disable=SC2086
        "$eilc" step "$config" --case "$case" --trial "$dir/trial$k.csv" \
            -o "$dir/u$((k + 1)).csv" --report "$dir/step$k.yaml" --run "$M" --iteration "$k" \
            $sets 2>"$dir/step.err" || { cat "$dir/step.err" >&2; fail "step $k"; }
        truths="$truths $dir/truth$k.csv"
        input="--input $dir/u$((k + 1)).csv"
        k=$((k + 1))
    done
    # shellcheck disable=SC2086
    "$eilc" evaluate $truths > "$dir/eval.csv"
    k=0
    while [ "$k" -le "$K" ]; do
        want=$(awk -F, -v c="$case" -v m="$M" -v k="$k" '$1 == c && $2 == m && $3 == k {print $4 "," $5 "," $6}' "$dir/run.csv")
        got_rho=$(awk -F, -v k="$k" 'NR > 1 && $1 == k {print $2 "," $3}' "$dir/eval.csv")
        got_est=$(sed -n 's/^rmse_est: \([^ ]*\).*/\1/p' "$dir/step$k.yaml")
        [ -n "$want" ] || fail "no row for run $M iteration $k in eilc run's CSV"
        [ "$want" = "$got_rho,$got_est" ] ||
            fail "run $M, k = $k: eilc run: $want; offline loop: $got_rho,$got_est"
        if [ "$M" -eq 0 ] && [ "$k" -ge 1 ]; then
            # the time and u columns of the traces (case,iteration,t,time_s,r,u...) and t, u of
            # u_k.csv: the traces' time_s is the logs' t, byte for byte
            awk -F, -v c="$case" -v k="$k" '$1 == c && $2 == k {print $4 "," $6}' "$dir/traj.csv" > "$dir/u_run.txt"
            awk -F, 'NR > 1 {print $1 "," $2}' "$dir/u$k.csv" > "$dir/u_loop.txt"
            [ -s "$dir/u_run.txt" ] || fail "no traces of iteration $k"
            cmp -s "$dir/u_run.txt" "$dir/u_loop.txt" || fail "u_$k differs from eilc run's"
        fi
        k=$((k + 1))
    done
done
echo "ok: $config '$case' $sets: u_1..u_$K and rho, rmse, rmse_est of k = 0..$K of runs 0, 1 equal eilc run's"
