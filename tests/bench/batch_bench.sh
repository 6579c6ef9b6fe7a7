#!/usr/bin/env bash
# The batch benchmark: `ctab-build batch` of configs/lines/packing_line.yaml
# (six tables: 16 per axis, two two-robot cells and one three-robot cell).
#   (a) a second run of the unchanged manifest: wall time (target < 1 s);
#   (b) the whole batch on this machine's cores with the default
#       parallelism, against the tables built alone on one thread each
#       (`ctab-build build --threads 1`): ratio = batch wall /
#       (sum of single-table CPU times / cores), target <= 1.15.
# A loaded machine inflates that ratio whatever the batch does, so two more
# figures tell the schedule from the load: the cores the batch got (its
# CPU / its wall), and a control, the same six single-thread builds as
# separate processes, `cores` at a time (xargs -P): the best schedule the
# machine allows at that moment; batch wall / control wall is the batch's
# own overhead. And the batch one table at a time with all cores' threads
# (--threads cores), the schedule before tables went side by side. Medians over $BENCH_ROUNDS rounds (default 3); the load
# average is printed before and after.
# Invariant: each batch table is byte-identical to its table built alone
# (the run fails if not). Run through `ci/bench --only batch`, or alone:
#   tests/bench/batch_bench.sh [BUILD_DIR]
# Figures: docs/benchmarks.md, "batch".
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
build_dir=${1:-${BUILD_DIR:-build}}
rounds=${BENCH_ROUNDS:-3}
ctab_build="$build_dir/builder/tools/ctab-build"
manifest="$root/configs/lines/packing_line.yaml"
if [ ! -x "$ctab_build" ]; then
  echo "batch_bench: $ctab_build not found; build first" >&2
  exit 1
fi
if [ ! -x /usr/bin/time ]; then
  echo "batch_bench: /usr/bin/time (GNU time) is needed for CPU times" >&2
  exit 1
fi
out=${BENCH_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/ctab-batch-bench-XXXXXX")}
mkdir -p "$out"
export SOURCE_DATE_EPOCH=1
cores=$(nproc)
loadavg() { cut -d' ' -f1-3 /proc/loadavg; }

# Runs "$@" under GNU time, its output in $out/last.out; prints "wall cpu"
# (cpu = user + sys, children included).
timed() {
  /usr/bin/time -f "%e %U %S" -o "$out/time" "$@" > "$out/last.out"
  awk '{ printf "%.3f %.3f\n", $1, $2 + $3 }' "$out/time"
}

median() {  # of the numbers on stdin
  sort -g | awk '{ v[n++] = $1 } END {
    if (n == 0) { print "nan"; exit }
    print (n % 2) ? v[(n - 1) / 2] : (v[n / 2 - 1] + v[n / 2]) / 2 }'
}

echo "== batch: $manifest, $rounds rounds, $cores cores, load average before: $(loadavg)"
batch="$out/line"
rm -rf "$batch"
"$ctab_build" batch "$manifest" -o "$batch" --quiet > /dev/null

# (a) The second run: nothing to build.
: > "$out/second"
for ((r = 0; r < rounds; r++)); do
  timed "$ctab_build" batch "$manifest" -o "$batch" --quiet | cut -d' ' -f1 >> "$out/second"
  grep -q "0 built, 6 unchanged" "$out/last.out" || {
    echo "batch_bench: the second run rebuilt something: $(cat "$out/last.out")" >&2
    exit 1
  }
done
second=$(median < "$out/second")

# (b) Each table alone on one thread, from the resolved config the batch
# wrote next to it; rounds interleaved with the batch runs so that drift in
# the load hits both alike.
configs=("$batch"/*.yaml)
: > "$out/batch_wall"
: > "$out/batch_cpu"
: > "$out/control_wall"
: > "$out/serial_wall"
for ((r = 0; r < rounds; r++)); do
  for config in "${configs[@]}"; do
    name=$(basename "$config" .yaml)
    read -r _ cpu < <(timed "$ctab_build" build "$config" -o "$out/$name.single.ctab" \
      --threads 1 --quiet)
    echo "$cpu" >> "$out/cpu.$name"
  done
  read -r wall cpu < <(timed "$ctab_build" batch "$manifest" -o "$batch" --force --quiet)
  echo "$wall" >> "$out/batch_wall"
  echo "$cpu" >> "$out/batch_cpu"
  read -r control _ < <(timed bash -c 'printf "%s\n" "${@:2}" |
    xargs -P "$1" -I{} "$0" build {} -o {}.control.ctab --threads 1 --quiet' \
    "$ctab_build" "$cores" "${configs[@]}")
  echo "$control" >> "$out/control_wall"
  read -r serial _ < <(timed "$ctab_build" batch "$manifest" -o "$out/serial" --force --quiet \
    --threads "$cores")
  echo "$serial" >> "$out/serial_wall"
  echo "   round $((r + 1)): batch ${wall} s wall, ${cpu} s CPU; control ${control} s;" \
    "one at a time ${serial} s"
done
sum_cpu=0
for config in "${configs[@]}"; do
  name=$(basename "$config" .yaml)
  cpu=$(median < "$out/cpu.$name")
  printf "   %-28s single-table CPU (1 thread) %6.2f s\n" "$name" "$cpu"
  sum_cpu=$(awk -v a="$sum_cpu" -v b="$cpu" 'BEGIN { print a + b }')
  cmp -s "$out/$name.single.ctab" "$batch/$name.ctab" &&
    cmp -s "$out/$name.single.ctab" "$out/serial/$name.ctab" || {
    echo "batch_bench: $name: the batch table differs from the table built alone" >&2
    exit 1
  }
done
batch_wall=$(median < "$out/batch_wall")
batch_cpu=$(median < "$out/batch_cpu")
control_wall=$(median < "$out/control_wall")
serial_wall=$(median < "$out/serial_wall")
echo "   load average after: $(loadavg)"
awk -v s="$second" -v w="$batch_wall" -v bc="$batch_cpu" -v k="$control_wall" -v c="$sum_cpu" \
    -v n="$cores" -v q="$serial_wall" 'BEGIN {
  printf "second run, unchanged manifest:            %6.3f s wall  (target < 1 s)\n", s
  printf "batch of 6, default parallelism:           %6.2f s wall, %.2f s CPU (%.2f cores)\n", w, bc, bc / w
  printf "sum of single-table CPU / %d cores:         %6.2f s\n", n, c / n
  printf "ratio wall / (CPU sum / cores):            %6.3f    (target <= 1.15)\n", w / (c / n)
  printf "control, %d single-table processes at once: %6.2f s wall; batch / control %.3f\n", n, k, w / k
  printf "one table at a time, %d threads:            %6.2f s wall; ratio %.3f\n", n, q, q / (c / n) }'
echo "tables: byte-identical to the tables built alone"
echo "batch_bench: outputs in $out"
