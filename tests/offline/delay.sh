#!/bin/sh
# A machine that applies its input d = 10 samples late (eilc simulate --delay 10, issue 12):
#   - eilc step --delay 10 converges: the true rho_k (eilc evaluate) falls below 10 % by k = 4
#     and decreases at every k; the filter's NIS is consistent at every k (no warning);
#   - eilc step --delay 0 (the delay ignored) on the same logs k >= 1: the report's NIS says
#     consistent: false and step warns that the model and the data disagree.
# usage: delay.sh EILC
set -eu
eilc=$1
config=$(cd "$(dirname "$0")" && pwd)/joint.yaml
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
K=4 d=10
input= truths= k=0
while [ "$k" -le "$K" ]; do
    "$eilc" simulate "$config" $input --delay $d --iteration $k -o "$dir/trial$k.csv" --truth "$dir/truth$k.csv"
    "$eilc" step "$config" --trial "$dir/trial$k.csv" --delay $d -o "$dir/u$((k + 1)).csv" \
        --report "$dir/right$k.yaml" 2>"$dir/right.err"
    [ ! -s "$dir/right.err" ] || { cat "$dir/right.err" >&2; fail "k = $k: a warning with the right delay"; }
    grep -q '^  consistent: true$' "$dir/right$k.yaml" || fail "k = $k: NIS inconsistent with the right delay"
    if [ "$k" -ge 1 ]; then
        "$eilc" step "$config" --trial "$dir/trial$k.csv" --delay 0 -o "$dir/wrong.csv" \
            --report "$dir/wrong$k.yaml" 2>"$dir/wrong.err"
        grep -q '^  consistent: false$' "$dir/wrong$k.yaml" || fail "k = $k: --delay 0 not flagged"
        grep -q 'warning: the model and the data disagree' "$dir/wrong.err" || fail "k = $k: no warning"
        echo "k = $k: NIS mean $(sed -n 's/^  mean: //p' "$dir/right$k.yaml") (--delay $d), $(sed -n 's/^  mean: //p' "$dir/wrong$k.yaml") (--delay 0)"
    fi
    truths="$truths $dir/truth$k.csv"
    input="--input $dir/u$((k + 1)).csv"
    k=$((k + 1))
done
# shellcheck disable=SC2086
"$eilc" evaluate $truths > "$dir/rho.csv"
cat "$dir/rho.csv"
awk -F, 'NR > 2 && $2 >= prev { bad = 1 } NR > 1 { prev = $2; last = $2 } END { exit bad || !(last < 10) }' \
    "$dir/rho.csv" || fail "rho_k does not fall below 10 % monotonically"
echo "ok: the delayed machine converges with --delay $d, and --delay 0 is flagged by the NIS"
