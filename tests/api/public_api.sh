#!/bin/sh
# The public API against `eilc run` on the same configuration (tests/api/public_api.c).
# usage: public_api.sh EILC PUBLIC_API_BINARY PAPER.yaml
set -eu
eilc=$1 api=$2 paper=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$eilc" run "$paper" -q -j 1 -o "$dir/run.csv" --set sampling.N=200 --set ilc.iterations=3 \
    --set montecarlo.runs=2 \
    --set 'cases=[{name: a, Wu: 0.1, lambda: 1}, {name: b, Wu: 0.01, lambda: 1, solver: riccati}]'
"$api" "$paper" "$dir/run.csv"
