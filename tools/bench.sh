#!/usr/bin/env bash
# Benchmark eilc on this machine and print the figures (a benchmark, not a test).
#
#   tools/bench.sh            everything; the lifted end-to-end run of configs/paper.yaml alone
#                             takes ~15 minutes
#   tools/bench.sh --quick    the end-to-end runs with 10 Monte Carlo runs instead of 100
#   tools/bench.sh --baseline COMMIT [--quick]
#                             also configs/paper.yaml as a user runs it (100 runs, --jobs 2) with
#                             this build and with COMMIT's (built once in build-baseline/ from a
#                             git worktree), in turn, three times each: wall and user seconds
#                             (medians) and their ratio, measured side by side
#   tools/bench.sh --baseline COMMIT --side-only
#                             that comparison alone (~2 minutes)
#   tools/bench.sh --pf-only [--baseline COMMIT]
#                             the particle filter's figures alone (sections 6 and 6b, ~3
#                             minutes); with --baseline, 6b also with COMMIT's build, in turn
#
# Prints and writes to results/bench/:
#   components.csv   time per ILC iteration split into trial, linearisation, T, H, solve, the
#                    whole lifted and Riccati updates, and plain dsyrk / dpotrf / dgemm of the
#                    same size, for N = 250 ... 4000 (tools/eilc_bench.c), with 1 and all threads
#   summary.txt      growth exponents, GFlop/s, end-to-end wall times of configs/paper.yaml with
#                    each solver, peak memory at N = 4000, and the ratio to the numpy
#                    implementation of docs/definition.md (tests/reference/eilc_ref.py), the particle
#                    filter's particle-steps per second against numpy (pf_c.csv, pf_numpy.csv),
#                    the constrained update against the unconstrained one and OSQP (qp.csv)
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
baseline=
side_only=0
pf_only=0
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --baseline) baseline=${2:?--baseline needs a commit}; shift ;;
    --side-only) side_only=1 ;;
    --pf-only) pf_only=1 ;;
    *) echo "usage: tools/bench.sh [--quick] [--baseline COMMIT [--side-only]] [--pf-only]" >&2; exit 2 ;;
  esac
  shift
done
if [ $side_only = 1 ] && [ -z "$baseline" ]; then
  echo "tools/bench.sh: --side-only needs --baseline COMMIT" >&2
  exit 2
fi
if [ $side_only = 1 ] && [ $pf_only = 1 ]; then
  echo "tools/bench.sh: --side-only and --pf-only exclude each other" >&2
  exit 2
fi
runs=100
[ $quick = 1 ] && runs=10

tools/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target eilc eilc_bench eilc_bench_pf eilc_bench_qp >/dev/null
py=$(tools/python.sh)
out=results/bench
mkdir -p "$out"
summary="$out/summary.txt"
: >"$summary"
say() { echo "$@" | tee -a "$summary"; }

say "eilc benchmark, $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
say "OpenBLAS: $(dpkg-query -W -f='${Version}' libopenblas0-pthread 2>/dev/null || echo unknown), build $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
say ""

# 0. Side by side with an older build (--baseline COMMIT): configs/paper.yaml as a user runs it,
# the two binaries in turn (A B A B A B) so that a drift of the machine's speed hits both.
if [ -n "$baseline" ]; then
  bdir=build-baseline
  if [ ! -x "$bdir/eilc" ] || [ "$(cat "$bdir/COMMIT" 2>/dev/null)" != "$(git rev-parse "$baseline")" ]; then
    rm -rf "$bdir"
    git worktree remove --force "$bdir-src" 2>/dev/null || true
    git worktree add --detach "$bdir-src" "$baseline" >/dev/null
    cmake -S "$bdir-src" -B "$bdir" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$bdir" -j "$(nproc)" --target eilc >/dev/null
    git rev-parse "$baseline" >"$bdir/COMMIT"
  fi
fi
if [ -n "$baseline" ] && [ $pf_only = 0 ]; then
  say "== Side by side: configs/paper.yaml, $runs runs, --jobs $(nproc), this build (A) and $baseline (B), in turn =="
  : >"$out/side_a.txt"
  : >"$out/side_b.txt"
  for rep in 1 2 3; do
    /usr/bin/time -a -f "%e %U" -o "$out/side_a.txt" build/eilc run configs/paper.yaml --runs "$runs" \
      -q -o "$out/side_a.csv"
    /usr/bin/time -a -f "%e %U" -o "$out/side_b.txt" "$bdir/eilc" run configs/paper.yaml --runs "$runs" \
      -q -o "$out/side_b.csv"
  done
  # the rows compared without comment lines (older builds ended the file with a # config-hash line)
  if cmp -s "$out/side_a.csv" "$out/side_b.csv"; then same="identical files"
  elif cmp -s <(grep -v '^#' "$out/side_a.csv") <(grep -v '^#' "$out/side_b.csv"); then
    same="identical rows (the files differ in comment lines only)"
  else same="the rows differ"; fi
  "$py" - "$out" "$same" <<'PY' | tee -a "$summary"
import statistics, sys
out, same = sys.argv[1], sys.argv[2]
def med(name):
    rows = [list(map(float, l.split())) for l in open("%s/side_%s.txt" % (out, name)) if l.strip()]
    return statistics.median(r[0] for r in rows), statistics.median(r[1] for r in rows), len(rows)
aw, au, n = med("a")
bw, bu, _ = med("b")
print("A (this build): wall %.1f s, user %.1f s; B: wall %.1f s, user %.1f s (medians of %d)" % (aw, au, bw, bu, n))
print("B/A: wall %.2fx, user %.2fx; %s" % (bw / aw, bu / au, same))
PY
  say ""
  [ $side_only = 1 ] && exit 0
fi

if [ $pf_only = 0 ]; then
# 1. Components per N, single-threaded BLAS and all threads.
say "== Time per ILC iteration [ms] (best of repeated calls) =="
for th in 1 "$(nproc)"; do
  OPENBLAS_NUM_THREADS=$th build/eilc_bench 250 500 1000 2000 4000 >"$out/components_t$th.csv"
done
"$py" - "$out" "$(nproc)" <<'PY' | tee -a "$summary"
import csv, math, sys
out, cores = sys.argv[1], sys.argv[2]
def load(th):
    return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open("%s/components_t%s.csv" % (out, th)))]
def slope(rows, key, nmin=500):
    xs = [math.log(r["N"]) for r in rows if r["N"] >= nmin]
    ys = [math.log(r[key]) for r in rows if r["N"] >= nmin]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
for th in ("1", cores):
    rows = load(th)
    print("BLAS threads: %s" % th)
    print("%6s %8s %9s %8s %8s %8s | %9s %9s | %8s %8s %8s | %7s %7s | %s" % (
        "N", "trial", "linearise", "T", "H", "solve", "lifted", "riccati", "syrk", "potrf",
        "gemm", "lifted", "gemm", "lifted/(syrk+potrf)"))
    print("%6s %8s %9s %8s %8s %8s | %9s %9s | %8s %8s %8s | %7s %7s |" % (
        "", "", "", "", "", "", "update", "update", "", "", "", "GF/s", "GF/s"))
    for r in rows:
        ms = lambda k: "%.3f" % (1e3 * r[k])
        print("%6d %8s %9s %8s %8s %8s | %9s %9s | %8s %8s %8s | %7.1f %7.1f | %.2f" % (
            r["N"], ms("trial_s"), ms("linearise_s"), ms("T_s"), ms("H_s"), ms("solve_s"),
            ms("lifted_s"), ms("riccati_s"), ms("syrk_s"), ms("potrf_s"), ms("gemm_s"),
            r["lifted_gflops"], r["gemm_gflops"], r["lifted_s"] / (r["syrk_s"] + r["potrf_s"])))
    print("growth exponent (fit over N >= 500): trial %.2f, lifted update %.2f, riccati update %.2f"
          % (slope(rows, "trial_s"), slope(rows, "lifted_s"), slope(rows, "riccati_s")))
    r1000 = [r for r in rows if r["N"] == 1000][0]
    print("at N = 1000: riccati update / trial = %.2f; lifted update / trial = %.1f; the "
          "optimality check of each update %.3f ms (%.0f %% of a Riccati update)"
          % (r1000["riccati_s"] / r1000["trial_s"], r1000["lifted_s"] / r1000["trial_s"],
             1e3 * r1000["check_s"], 100 * r1000["check_s"] / r1000["riccati_s"]))
    print()
PY

# 2. End to end: configs/paper.yaml with each solver; riccati with --jobs 1 and --jobs 2 for the
# speed-up of the worker pool (single-threaded BLAS in every worker).
say "== End to end: configs/paper.yaml, 5 cases x $runs runs x 101 trials =="
for spec in "riccati 1" "riccati $(nproc)" "lifted $(nproc)"; do
  read -r solver jobs <<<"$spec"
  /usr/bin/time -f "%e %M" -o "$out/time_${solver}_j$jobs.txt" \
    build/eilc run configs/paper.yaml --runs "$runs" --set ilc.solver=$solver --jobs "$jobs" -q \
    -o "$out/paper_${solver}_j$jobs.csv"
  read -r secs kb <"$out/time_${solver}_j$jobs.txt"
  extra=""
  [ "$runs" != 100 ] && extra=" (x $((100 / runs)) for 100 runs: $(awk -v s="$secs" -v f=$((100 / runs)) 'BEGIN{printf "%.0f", s*f}') s)"
  say "$(printf '%-8s --jobs %d %8.1f s  peak %6.1f MiB%s' "$solver" "$jobs" "$secs" "$(awk -v k="$kb" 'BEGIN{print k/1024}')" "$extra")"
done
if cmp -s "$out/paper_riccati_j1.csv" "$out/paper_riccati_j$(nproc).csv"; then same="identical files"; else same="FILES DIFFER"; fi
read -r s1 _ <"$out/time_riccati_j1.txt"
read -r sj _ <"$out/time_riccati_j$(nproc).txt"
say "$(awk -v a="$s1" -v b="$sj" -v j="$(nproc)" -v c="$same" 'BEGIN{printf "speed-up of --jobs %d over --jobs 1 (riccati): %.2fx, %s", j, a/b, c}')"
say ""

# 2b. An LTI plant: T and W do not change between iterations (nor between runs of a case), so
# the lifted solver builds T and factors H once per case (and worker) and then only solves.
say "== LTI plant, configs/joint_lti.yaml (N = 1000, stationary_kf), 2 runs x 51 trials, --jobs 1 =="
for solver in lifted riccati; do
  /usr/bin/time -f "%e %M" -o "$out/time_lti_$solver.txt" \
    build/eilc run configs/joint_lti.yaml --runs 2 --set estimator.type=stationary_kf \
    --set ilc.iterations=50 --set "cases=[{name: a, Wu: 0.1, lambda: 1}]" \
    --set ilc.solver=$solver --jobs 1 -q -o "$out/lti_$solver.csv"
  read -r secs kb <"$out/time_lti_$solver.txt"
  say "$(awk -v s="$secs" -v n="$solver" 'BEGIN{printf "%-8s %6.2f s in all, %.2f ms per trial + update (T built and H factored once per case)", n, s, 1000*s/102}')"
done
say ""

# 2c. The RTS smoother (estimator.smoother: rts): the same runs with and without it, the
# joint (configs/smoother.yaml, Riccati solver), one thread; best of three each.
say "== RTS smoother, configs/smoother.yaml (joint, N = 1000, riccati), 10 runs x 4 cases x 21 trials, --jobs 1 =="
for smoother in none rts; do
  best=
  for rep in 1 2 3; do
    /usr/bin/time -f "%e" -o "$out/time_smoother_$smoother.txt" \
      build/eilc run configs/smoother.yaml --runs 10 --set ilc.iterations=20 \
      --set estimator.smoother=$smoother --jobs 1 -q -o "$out/smoother_$smoother.csv"
    secs=$(cat "$out/time_smoother_$smoother.txt")
    best=$(awk -v a="$secs" -v b="${best:-1e9}" 'BEGIN{print (a < b) ? a : b}')
  done
  eval "best_$smoother=$best"
  say "$(awk -v s="$best" -v n="$smoother" 'BEGIN{printf "smoother %-5s %6.2f s, %.3f ms per trial + update", n, s, 1000*s/840}')"
done
say "$(awk -v a="$best_none" -v b="$best_rts" 'BEGIN{printf "the smoother costs %.2fx the filter-only run", b/a}')"
say ""

# 3. Peak memory at N = 4000 (one run, 2 iterations, each solver).
say "== Peak memory (max RSS) at N = 4000, one run of 3 trials =="
for solver in riccati lifted; do
  /usr/bin/time -f "%e %M" -o "$out/mem_$solver.txt" \
    build/eilc run configs/paper.yaml --runs 1 --set sampling.N=4000 --set ilc.iterations=2 \
    --set "cases=[{name: m, solver: $solver}]" -q -o "$out/mem_$solver.csv"
  read -r secs kb <"$out/mem_$solver.txt"
  say "$(printf '%-8s %8.1f MiB  (one N x N matrix = %.1f MiB)' "$solver" "$(awk -v k="$kb" 'BEGIN{print k/1024}')" "$(awk 'BEGIN{print 4000*4000*8/1048576}')")"
done
say ""

# 4. Against the straightforward numpy implementation of docs/definition.md: per ILC iteration (trial +
# lifted update), numpy's own timings against eilc's components above (1 BLAS thread both).
say "== Against tests/reference/eilc_ref.py (numpy, lifted), per ILC iteration, 1 thread =="
for N in 500 1000; do
  OPENBLAS_NUM_THREADS=1 "$py" tests/reference/eilc_ref.py tests/reference/joint_deterministic.yaml \
    --set sampling.N=$N --set ilc.iterations=3 --set "cases=[{name: a, Wu: 0.1, lambda: 1}]" \
    --time -o "$out/ref_$N.csv" 2>"$out/ref_$N.log"
done
"$py" - "$out" <<'PY' | tee -a "$summary"
import csv, re, sys
out = sys.argv[1]
rows = {int(float(r["N"])): r for r in csv.DictReader(open(out + "/components_t1.csv"))}
for N in (500, 1000):
    mean = {}
    for line in open("%s/ref_%d.log" % (out, N)):
        m = re.match(r"eilc_ref time: mean (\w+)\s+([0-9.e-]+) s", line)
        if m:
            mean[m.group(1)] = float(m.group(2))
    ref = mean["trial"] + mean["T"] + mean["H"] + mean["solve"]
    r = rows[N]
    lifted = float(r["trial_s"]) + float(r["lifted_s"])
    ric = float(r["trial_s"]) + float(r["riccati_s"])
    print("N = %4d: numpy %8.1f ms (trial %.1f, T %.1f, H %.1f, solve %.1f); eilc lifted %.2f ms "
          "(%.0fx faster), eilc riccati %.3f ms (%.0fx faster)" % (
              N, 1e3 * ref, 1e3 * mean["trial"], 1e3 * mean["T"], 1e3 * mean["H"],
              1e3 * mean["solve"], 1e3 * lifted, ref / lifted, 1e3 * ric, ref / ric))
PY
say ""

# 5. The reference filter: O(N) per pass for any window (a compensated running sum above 128).
say "== Reference (4 moving averages of length L over N samples) =="
for spec in "1000 100" "40000 40000" "10000000 100" "10000000 10000000"; do
  # shellcheck disable=SC2086 # N and L are words
  say "$(build/eilc_bench --reference $spec)"
done
say ""
fi # sections 1-5
# 6. The particle filter (issue 11): particle-steps per second on one core, for the 2-state
# linear-Gaussian benchmark of LowLevelParticleFilters.jl (it publishes 7.4e6 single-threaded)
# and the joint's model, against a vectorised numpy PF on the same two models (tools/bench_pf.py).
# The two programs take turns, three times each (C numpy C numpy C numpy), and each row's best
# is kept: a drift of the shared host's speed then hits both sides of the ratio alike.
say "== Particle filter: particle-steps per second, one core (targets: 3e7 lgss, 10x numpy at 1000 particles; best of 3 in turn) =="
for rep in 1 2 3; do
  OPENBLAS_NUM_THREADS=1 build/eilc_bench_pf >"$out/pf_c_$rep.csv" 2>"$out/pf_protocol_$rep.txt"
  OPENBLAS_NUM_THREADS=1 "$py" tools/bench_pf.py >"$out/pf_numpy_$rep.csv"
done
for rep in 1 2 3; do say "$(cat "$out/pf_protocol_$rep.txt")"; done
"$py" - "$out" <<'PY' | tee -a "$summary"
import csv, sys
out = sys.argv[1]
def best(name):
    rows = {}
    for rep in (1, 2, 3):
        for r in csv.DictReader(open("%s/%s_%d.csv" % (out, name, rep))):
            k = (r["model"], int(r["particles"]), int(r["T"]))
            rows[k] = max(rows.get(k, 0.0), float(r["particle_steps_per_s"]))
    return rows
c, n = best("pf_c"), best("pf_numpy")
print("%9s %5s %12s %12s %7s %12s %12s %7s" % ("particles", "T", "eilc lgss", "numpy lgss", "ratio",
                                                "eilc joint", "numpy joint", "ratio"))
for (model, np_, T), v in sorted(c.items(), key=lambda kv: (kv[0][1], kv[0][2])):
    if model != "lgss":
        continue
    j, nl, nj = c[("joint", np_, T)], n[("lgss", np_, T)], n[("joint", np_, T)]
    print("%9d %5d %12.3g %12.3g %6.1fx %12.3g %12.3g %6.1fx" % (np_, T, v, nl, v / nl, j, nj, j / nj))
PY
say ""
# 6b. The particle filter end to end on the joint, as a user runs it: one job, 1000 particles,
# N = 1000, the CPU time (user + system) of 42 trials (41 iterations) minus that of 2 (1
# iteration) over 40 trials, best of three each: particle-steps per second per trial, everything
# of a trial included (40 trials apart, so that OpenBLAS's start-up spin, 0.1-0.25 s of CPU that
# the difference cancels only on average, weighs little).
# With --baseline the two builds take turns (A B A B A B) for each trial count.
say "== Particle filter end to end: the joint, 1000 particles, N = 1000, --jobs 1 (target 2.5e7) =="
pfcase='cases=[{name: pf, Wu: 0.1, lambda: 1, estimator: {type: pf, particles: 1000}}]'
pfbins=(build/eilc)
[ -n "$baseline" ] && pfbins+=("$bdir/eilc")
declare -A best # best["build,iterations"]: the least CPU seconds of three
for rep in 1 2 3; do
  for it in 1 41; do
    for b in "${!pfbins[@]}"; do
      /usr/bin/time -f "%U %S" -o "$out/time_pf.txt" "${pfbins[$b]}" run configs/paper.yaml \
        --runs 1 --jobs 1 --set ilc.iterations=$it --set "$pfcase" -q -o "$out/pf_$it.csv"
      best[$b,$it]=$(awk -v b="${best[$b,$it]:-1e9}" '{s = $1 + $2; print (s < b) ? s : b}' \
        "$out/time_pf.txt")
    done
  done
done
for b in "${!pfbins[@]}"; do
  label="this build"
  [ "$b" = 1 ] && label=$baseline
  say "$(awk -v l="$label" -v a="${best[$b,1]}" -v b="${best[$b,41]}" 'BEGIN{printf "%s: CPU: 2 trials %.2f s, 42 trials %.2f s: %.3g particle-steps/s per trial", l, a, b, 40 * 1000 * 1000 / (b - a)}')"
done
say ""
[ $pf_only = 1 ] && exit 0
# 6c. O(N) memory with the Riccati solver: peak RSS of one run of 3 trials at N = 10^6 and 10^7
# (one job), and the bytes per sample between them.
say "== Peak memory (max RSS), Riccati solver, one run of 3 trials, --jobs 1 (target <= 200 B/sample) =="
for N in 1000000 10000000; do
  /usr/bin/time -f "%e %M" -o "$out/mem_N$N.txt" build/eilc run configs/paper.yaml --runs 1 --jobs 1 \
    --set sampling.N=$N --set ilc.iterations=2 --set "cases=[{name: m}]" -q -o "$out/mem_N$N.csv"
  read -r secs kb <"$out/mem_N$N.txt"
  eval "kb_$N=$kb"
  say "$(awk -v n="$N" -v s="$secs" -v k="$kb" 'BEGIN{printf "N = %8d: %7.1f MiB peak (%.0f B per sample), %.1f s", n, k/1024, k*1024/n, s}')"
done
say "$(awk -v a="$kb_1000000" -v b="$kb_10000000" 'BEGIN{printf "per sample between the two: %.0f B", (b - a) * 1024 / 9e6}')"
say ""
# 7. The constrained update (issue 20): the Riccati interior-point solver with input, rate and
# output bounds against the unconstrained Riccati update, N = 250 ... 1e5 (targets: <= 20x at
# N = 1000, linear growth), and OSQP from PyPI on the same QP at N = 1000 (target: >= 10x
# faster; tools/bench_qp.py, OSQP's own C timers). One thread.
say "== Constrained update: Riccati interior point against the unconstrained update and OSQP, one thread =="
OPENBLAS_NUM_THREADS=1 build/eilc_bench_qp 250 1000 4000 10000 100000 >"$out/qp.csv"
"$py" - "$out" <<'PY' | tee -a "$summary"
import csv, math, sys
rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(sys.argv[1] + "/qp.csv"))]
print("%7s %11s | %-22s | %-22s | %-22s | %-22s | %s" % (
    "N", "unconstr.", "u bounds", "du bounds", "z bounds", "all bounds", "lifted, all"))
print("%7s %11s | %-22s | %-22s | %-22s | %-22s |" % ("", "ms", *["ms (x, iterations)"] * 4))
for r in rows:
    cells = ["%8.3f (%5.1fx, %2d)" % (1e3 * r[k + "_s"], r[k + "_s"] / r["unconstrained_s"],
                                     r[k + "_it"]) for k in ("u", "du", "z", "all")]
    print("%7d %11.3f | %s | %s" % (r["N"], 1e3 * r["unconstrained_s"], " | ".join(cells),
          "%.1f ms" % (1e3 * r["lifted_all_s"]) if not math.isnan(r["lifted_all_s"]) else "-"))
def slope(key):
    xs = [math.log(r["N"]) for r in rows if r["N"] >= 1000]
    ys = [math.log(r[key]) for r in rows if r["N"] >= 1000]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
print("growth exponent (fit over N >= 1000): unconstrained %.2f, u %.2f, du %.2f, z %.2f, all %.2f"
      % tuple(slope(k + "_s") for k in ("unconstrained", "u", "du", "z", "all")))
PY
OPENBLAS_NUM_THREADS=1 build/eilc_bench_qp --dump "$out/qp_1000.txt" 1000 >"$out/qp_1000.csv"
pyqp=$(tools/pyenv.sh build/pyenv-qp)
OPENBLAS_NUM_THREADS=1 "$pyqp" tools/bench_qp.py "$out/qp_1000.txt" "$out/qp_1000.csv" | tee -a "$summary"
say ""
say "figures written to $out/"
