#!/usr/bin/env bash
# The query latency at 1 kHz over DDS (loopback) with and without the
# real-time mode and busy-polling, on a quiet machine and under a CPU hog on
# every core (stress-ng --cpu N, Debian's stress-ng), side by side in one run.
#
#   tests/bench/realtime_bench.sh BUILD_DIR [SECONDS] [SPIN_US]
#
# Modes (server / ctab-sim):
#   plain    `ctab serve`, `ctab-sim --realtime` (paced at 1 kHz only)
#   rt       `ctab serve --realtime --cpu 1`, `ctab-sim --realtime
#            --rt-priority 80 --cpu 0` (the client library's real-time mode:
#            SCHED_FIFO 80, memory locked, pinned; Cyclone's threads inherit)
#   rt-xml   rt with configs/dds-realtime.xml (Cyclone's one receive thread
#            at SCHED_FIFO 85)
#   rt-spin  rt-xml with --spin-us SPIN_US (default 50) on both sides
# Each cell is one ctab-sim run of SECONDS (default 20) at 1 kHz on
# configs/two_delta.yaml; figures are ctab-sim's query latency (send to
# reply taken, per query), its missed deadlines (500 us cycle budget), the
# split of the tail (to the server, in it, back; medians over the queries
# above p99.9), and the page faults of the sim (minor / major, GNU time)
# and of the server (from /proc). Needs root (or CAP_SYS_NICE +
# CAP_IPC_LOCK) for the real-time rows; they are reported as not run
# otherwise.
set -uo pipefail
cd "$(dirname "$0")/../.."
build_dir=${1:?usage: realtime_bench.sh BUILD_DIR [SECONDS] [SPIN_US]}
seconds=${2:-20}
spin=${3:-50}
ctab=$build_dir/runtime/tools/ctab
ctab_build=$build_dir/builder/tools/ctab-build
ctab_sim=$build_dir/runtime/sim/ctab-sim
command -v stress-ng > /dev/null || { echo "realtime_bench: stress-ng missing (apt-get install stress-ng)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "realtime_bench: /usr/bin/time (GNU time) missing" >&2; exit 2; }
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
cpus=$(nproc)
splits=()

run() {  # $1 = plain | rt | rt-xml | rt-spin, $2 = quiet | hog
  local serve_rt=() sim_rt=() config=$PWD/configs/dds-loopback.xml
  case "$1" in
    plain) ;;
    *) serve_rt=(--realtime --rt-priority 80 --cpu $((cpus > 1 ? 1 : 0)))
       sim_rt=(--rt-priority 80 --cpu 0) ;;
  esac
  case "$1" in rt-xml | rt-spin) config=$PWD/configs/dds-realtime.xml ;; esac
  [ "$1" = rt-spin ] && serve_rt+=(--spin-us "$spin") && sim_rt+=(--spin-us "$spin")
  "$ctab" serve --cell two_delta --table "$work/t.ctab" --domain "$domain" --config "$config" \
    "${serve_rt[@]}" > "$work/serve.log" 2>&1 &
  server=$!
  sleep 1
  if ! kill -0 "$server" 2>/dev/null; then
    printf "| %-7s | %-5s | not run: %s |\n" "$1" "$2" "$(tail -1 "$work/serve.log")"
    server=""
    return
  fi
  if [ "$1" = rt-xml ] && [ "$2" = quiet ]; then
    # What the kernel says of the server's threads (the config applied?).
    threads=$(for t in /proc/"$server"/task/*; do
      printf "%s:%s " "$(cat "$t/comm")" \
        "$(chrt -p "${t##*/}" | awk -F': ' '{ sub(/^SCHED_/, "", $2); printf "%s%s", (NR > 1 ? "/" : ""), $2 }')"
    done)
  fi
  if [ "$2" = hog ]; then
    stress-ng --cpu "$cpus" --timeout $((seconds + 10))s > /dev/null 2>&1 &
    hog=$!
    sleep 1
  fi
  local flt0
  flt0=$(awk '{print $10, $12}' "/proc/$server/stat")
  /usr/bin/time -f "%R %F" -o "$work/sim.time" \
    "$ctab_sim" configs/two_delta.yaml --domain "$domain" --config "$config" \
    --seconds "$seconds" --realtime "${sim_rt[@]}" --connect-timeout 10 > "$work/sim.log" 2>&1
  local lat miss queries split sflt cflt
  lat=$(sed -nE 's/.*query latency: p50 ([0-9.]+) us, p99 ([0-9.]+) us, p99.9 ([0-9.]+) us, max ([0-9.]+) us.*/\1 | \2 | \3 | \4/p' "$work/sim.log")
  miss=$(sed -nE 's/.*service: ([0-9]+) missed deadlines.*/\1/p' "$work/sim.log")
  queries=$(sed -nE 's/.*queries: ([0-9]+) .*/\1/p' "$work/sim.log")
  split=$(sed -nE 's/.*tail split \(([0-9]+) queries above p99.9\): to server ([0-9.]+) us, in server ([0-9.]+) us, back ([0-9.]+) us \(medians\); slowest query: (.*) us/\2 \/ \3 \/ \4; slowest \5/p' "$work/sim.log")
  cflt=$(tail -1 "$work/sim.time" | awk '{print $1 " / " $2}')
  sflt=$(awk -v a="$flt0" 'BEGIN { split(a, f, " ") } { print $10 - f[1] " / " $12 - f[2] }' "/proc/$server/stat")
  if [ -z "$lat" ]; then
    printf "| %-7s | %-5s | not run: %s |\n" "$1" "$2" "$(grep -m1 'ctab-sim:' "$work/sim.log")"
  else
    printf "| %-7s | %-5s | %s | %s of %s | %s | %s |\n" "$1" "$2" "$lat" "${miss:-?}" "${queries:-?}" \
      "$cflt" "$sflt"
    splits+=("$1 $2: ${split:-?}")
  fi
  [ -n "$hog" ] && kill "$hog" 2>/dev/null && wait "$hog" 2>/dev/null
  hog=""
  kill "$server" 2>/dev/null
  wait "$server" 2>/dev/null
  server=""
}

echo "realtime_bench: ${seconds} s per cell at 1 kHz, $cpus CPUs, hog: stress-ng --cpu $cpus, spin $spin us," \
  "sched_rt_runtime_us $(cat /proc/sys/kernel/sched_rt_runtime_us) of $(cat /proc/sys/kernel/sched_rt_period_us)," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| mode    | load  | p50 us | p99 us | p99.9 us | max us | missed deadlines (500 us) | sim faults minor / major | server faults |"
echo "|---|---|---|---|---|---|---|---|---|"
threads=""
for load in quiet hog; do
  for mode in plain rt rt-xml rt-spin; do run "$mode" "$load"; done
done
echo "tail split, to server / in server / back, us (medians above p99.9):"
for s in "${splits[@]}"; do echo "  $s"; done
[ -n "$threads" ] && echo "rt-xml server threads (name:policy/priority): $threads"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
