#!/usr/bin/env bash
# The query latency at 1 kHz over DDS (loopback) with and without the
# real-time mode, on a quiet machine and under a CPU hog on every core
# (stress-ng --cpu N, Debian's stress-ng), side by side in one run.
#
#   tests/bench/realtime_bench.sh BUILD_DIR [SECONDS]
#
# Without real-time: `ctab serve` and `ctab-sim` as they are. With it:
# `ctab serve --realtime --cpu 1` (SCHED_FIFO 80, memory locked) and the
# sim under `chrt -f 80 taskset -c 0` (SCHED_FIFO 80 for all its threads,
# pinned). Each cell is one ctab-sim run of SECONDS (default 20) at 1 kHz
# in real time on configs/two_delta.yaml; figures are ctab-sim's query
# latency line (send to reply taken, per query) and its missed deadlines
# (500 us cycle budget). Needs root (or CAP_SYS_NICE + CAP_IPC_LOCK) for the
# real-time rows; they are reported as not run otherwise.
set -uo pipefail
cd "$(dirname "$0")/../.."
build_dir=${1:?usage: realtime_bench.sh BUILD_DIR [SECONDS]}
seconds=${2:-20}
ctab=$build_dir/runtime/tools/ctab
ctab_build=$build_dir/builder/tools/ctab-build
ctab_sim=$build_dir/runtime/sim/ctab-sim
command -v stress-ng > /dev/null || { echo "realtime_bench: stress-ng missing (apt-get install stress-ng)" >&2; exit 2; }
work=$(mktemp -d)
server=""
hog=""
cleanup() {
  [ -n "$server" ] && kill "$server" 2>/dev/null
  [ -n "$hog" ] && kill "$hog" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
"$ctab_build" build configs/two_delta.yaml -o "$work/t.ctab" --quiet || exit 2
domain=$((100 + $$ % 100))
export CTAB_DDS_TAG="ctab-rtbench-$$"
dds_config=$PWD/configs/dds-loopback.xml
cpus=$(nproc)

run() {  # $1 = rt | plain, $2 = quiet | hog
  local serve_rt=() sim_rt=()
  if [ "$1" = rt ]; then
    serve_rt=(--realtime --rt-priority 80 --cpu $((cpus > 1 ? 1 : 0)))
    sim_rt=(chrt -f 80 taskset -c 0)
  fi
  "$ctab" serve --cell two_delta --table "$work/t.ctab" --domain "$domain" --config "$dds_config" \
    "${serve_rt[@]}" > "$work/serve.log" 2>&1 &
  server=$!
  sleep 1
  if ! kill -0 "$server" 2>/dev/null; then
    printf "| %-9s | %-5s | not run: %s |\n" "$1" "$2" "$(tail -1 "$work/serve.log")"
    server=""
    return
  fi
  if [ "$2" = hog ]; then
    stress-ng --cpu "$cpus" --timeout $((seconds + 10))s > /dev/null 2>&1 &
    hog=$!
    sleep 1
  fi
  "${sim_rt[@]}" "$ctab_sim" configs/two_delta.yaml --domain "$domain" --config "$dds_config" \
    --seconds "$seconds" --realtime --connect-timeout 10 > "$work/sim.log" 2>&1
  local lat miss
  lat=$(sed -nE 's/.*query latency: p50 ([0-9.]+) us, p99 ([0-9.]+) us, p99.9 ([0-9.]+) us, max ([0-9.]+) us.*/\1 | \2 | \3 | \4/p' "$work/sim.log")
  miss=$(sed -nE 's/.*service: ([0-9]+) missed deadlines.*/\1/p' "$work/sim.log")
  queries=$(sed -nE 's/.*queries: ([0-9]+) .*/\1/p' "$work/sim.log")
  printf "| %-9s | %-5s | %s | %s of %s |\n" "$1" "$2" "${lat:-? | ? | ? | ?}" "${miss:-?}" "${queries:-?}"
  [ -n "$hog" ] && kill "$hog" 2>/dev/null && wait "$hog" 2>/dev/null
  hog=""
  kill "$server" 2>/dev/null
  wait "$server" 2>/dev/null
  server=""
}

echo "realtime_bench: ${seconds} s per cell at 1 kHz, $cpus CPUs, hog: stress-ng --cpu $cpus"
echo "| mode      | load  | p50 us | p99 us | p99.9 us | max us | missed deadlines (500 us) |"
echo "|---|---|---|---|---|---|---|"
for load in quiet hog; do
  for mode in plain rt; do run "$mode" "$load"; done
done
