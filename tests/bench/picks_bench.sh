#!/usr/bin/env bash
# The picks benchmark: what the table's false alarms cost a line, in picks
# per minute of ctab-sim (in process, simulated time, no pacing), side by
# side in one run for each cell and mode:
#   two-valued     a table built with --cells two (free / colliding cells)
#   three-valued   a table built with --cells three (boundary cells settled
#                  by the exact model)
#   exact          ctab-sim --exact-predictor: every motion decided by the
#                  exact model every 1 mm of TCP travel, an idealised
#                  reference (runtime/sim/exact_predictor.h)
# on configs/two_delta.yaml and configs/three_delta_line.yaml, normal and
# --shared-zone (every pick near the neighbours' ranges). Each run is
# PICKS_SECONDS of simulated time (default 60) for each seed of PICKS_SEEDS
# (default "1 2 3"); a table's ratio is its picks over the exact
# predictor's, summed over the seeds (the sim is deterministic for a seed
# and a set of answers, so the figures do not depend on the machine's load;
# wall times do). Target: three-valued >= 99 % of exact.
# The first seed's table runs also count, with --compare-exact, the table's
# answers against the exact predictor's on the same queries: its false
# alarms (of the motions the predictor finds free) and its free answers
# where the predictor finds a collision (0 for a rigorous table).
# Invariant: no run may actually collide (ctab-sim's exit status 1 fails
# the benchmark).
# Run through `ci/bench --only picks`, or alone:
#   tests/bench/picks_bench.sh [BUILD_DIR]
# Figures: docs/benchmarks.md, "picks".
set -euo pipefail
cd "$(dirname "$0")/../.."
build_dir=${1:-${BUILD_DIR:-build}}
seconds=${PICKS_SECONDS:-60}
seeds=${PICKS_SEEDS:-1 2 3}
configs=${PICKS_CONFIGS:-two_delta three_delta_line}
ctab_build="$build_dir/builder/tools/ctab-build"
ctab_sim="$build_dir/runtime/sim/ctab-sim"
for b in "$ctab_build" "$ctab_sim"; do
  [ -x "$b" ] || { echo "picks_bench: $b not found; build first" >&2; exit 1; }
done
out=${BENCH_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/ctab-picks-bench-XXXXXX")}
mkdir -p "$out"
export SOURCE_DATE_EPOCH=1
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }

echo "== picks: ${seconds} s simulated per run, seeds: $seeds, load average before: $(loadavg)"
for c in $configs; do
  for cells in two three; do
    "$ctab_build" build "configs/$c.yaml" -o "$out/$c.$cells.ctab" --cells "$cells" --quiet
  done
done

# One sim run; prints "picks wall_s" and keeps its output in $out.
run_sim() {
  local log=$1
  shift
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  "$ctab_sim" "$@" --seconds "$seconds" > "$log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  if [ "$rc" -ne 0 ]; then
    echo "picks_bench: ctab-sim $* exited $rc:" >&2
    cat "$log" >&2
    exit 1
  fi
  local picks
  picks=$(sed -nE 's/^  picks: ([0-9]+) in total.*/\1/p' "$log")
  [ -n "$picks" ] || { echo "picks_bench: no picks line in $log" >&2; exit 1; }
  awk -v p="$picks" -v a="$t0" -v b="$t1" 'BEGIN { printf "%d %.1f\n", p, b - a }'
}

printf "%-17s %-12s %-13s %9s %10s %8s %9s   %-16s %s\n" cell mode predictor "picks" "per min" \
  "vs exact" "wall(s)" "picks per seed" "false alarms / free-but-colliding (first seed)"
for c in $configs; do
  for zone in normal shared; do
    zflag=()
    [ "$zone" = shared ] && zflag=(--shared-zone)
    declare -A total=() wall=() per_seed=() compare=()
    for pred in two three exact; do
      total[$pred]=0
      wall[$pred]=0
      per_seed[$pred]=""
      compare[$pred]="-"
      first=1
      for seed in $seeds; do
        log="$out/$c.$zone.$pred.$seed.log"
        if [ "$pred" = exact ]; then
          args=(--exact-predictor)
        else
          args=(--table "$out/$c.$pred.ctab" --local)
          [ "$first" = 1 ] && args+=(--compare-exact)
        fi
        read -r p w < <(run_sim "$log" "configs/$c.yaml" "${args[@]}" "${zflag[@]}" --seed "$seed")
        total[$pred]=$((total[$pred] + p))
        wall[$pred]=$(awk -v a="${wall[$pred]}" -v b="$w" 'BEGIN { print a + b }')
        per_seed[$pred]="${per_seed[$pred]} $p"
        if [ "$first" = 1 ] && [ "$pred" != exact ]; then
          compare[$pred]=$(sed -nE 's/^  against the exact predictor: [0-9]+ answers compared, ([0-9]+) false alarms \(([0-9.]+)% of the ([0-9]+) it finds free\), ([0-9]+) free where.*/\1 of \3 (\2 %) \/ \4/p' "$log")
        fi
        first=0
      done
    done
    n=$(echo "$seeds" | wc -w)
    for pred in two three exact; do
      name=$([ "$pred" = exact ] && echo "exact" || echo "$pred-valued")
      awk -v c="$c" -v z="$zone" -v m="$name" -v p="${total[$pred]}" -v e="${total[exact]}" \
          -v n="$n" -v s="$seconds" -v w="${wall[$pred]}" -v ps="${per_seed[$pred]}" \
          -v cmp="${compare[$pred]}" 'BEGIN {
        printf "%-17s %-12s %-13s %9d %10.1f %7.1f%% %9.1f  %-16s %s\n", c, z, m, p, p / (n * s / 60),
          (e > 0 ? 100 * p / e : 0), w, ps, cmp }'
    done
    unset total wall per_seed compare
  done
done
echo "   load average after: $(loadavg)"
echo "picks_bench: outputs in $out"
