#!/usr/bin/env bash
# A lost server under a 1 kHz controller: how fast the client says so, whether
# the loop keeps its cycle in the safe state, and how fast answers come back
# once a server returns. Plain and real-time mode, quiet and under a CPU hog
# on every core (stress-ng), side by side in one run.
#
#   tests/bench/lost_server_bench.sh BUILD_DIR [SECONDS] [ROUNDS]
#
# Each cell is one `ctab-sim --realtime` run of SECONDS (default 20) at 1 kHz
# on configs/two_delta.yaml over DDS (loopback) with one `ctab serve`. Every
# SECONDS / (ROUNDS + 1) the server is killed with SIGKILL and started again
# half that time later (ROUNDS, default 2, kills per run). Figures:
#   detect     ctab-sim: the most cycles from the first missed deadline of a
#              spell to the client's lost report (target: 3)
#   periods    ctab-sim: the wall-clock period of every cycle (start to next
#              start), the maximum, and how many exceeded 1.1 ms, over the
#              whole run and in the safe state (target: none over 1.1 ms)
#   back       from the restarted server's "ready" line to the client's
#              "service back" line, per kill (target: <= 100 ms); both
#              stamped as they are written (bash's EPOCHREALTIME)
#   collisions the exact model's count over the run (must be 0)
# Beside each, a "local" row: the same paced ctab-sim in process (--local,
# no DDS, no server; the real-time row under chrt -f 80 / taskset -c 0 as
# the client library would set it), the period floor of the loop itself on
# this machine.
# CTAB_BENCH_KEEP=1 keeps the work directory: the last row's serve.log,
# sim.log and sim.err (each row overwrites the previous row's).
# The real-time rows need root (or CAP_SYS_NICE + CAP_IPC_LOCK); they are
# reported as not run otherwise.
set -uo pipefail
cd "$(dirname "$0")/../.."
build_dir=${1:?usage: lost_server_bench.sh BUILD_DIR [SECONDS] [ROUNDS]}
seconds=${2:-20}
rounds=${3:-2}
ctab=$build_dir/runtime/tools/ctab
ctab_build=$build_dir/builder/tools/ctab-build
ctab_sim=$build_dir/runtime/sim/ctab-sim
command -v stress-ng > /dev/null || { echo "lost_server_bench: stress-ng missing (apt-get install stress-ng)" >&2; exit 2; }
work=$(mktemp -d)
server=""
hog=""
sim=""
cleanup() {
  for p in $server $hog $sim; do kill -9 "$p" 2>/dev/null; done
  wait 2>/dev/null
  if [ -n "${CTAB_BENCH_KEEP:-}" ]; then echo "lost_server_bench: logs kept in $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT
"$ctab_build" build configs/two_delta.yaml -o "$work/t.ctab" --quiet || exit 2
domain=$((100 + $$ % 100))
export CTAB_DDS_TAG="ctab-lostbench-$$"
config=$PWD/configs/dds-loopback.xml
cpus=$(nproc)

stamp() {  # prefix each line with the wall-clock time it was read
  local line
  while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done
}

start_server() {  # $@ = extra flags; appends to serve.log
  "$ctab" serve --cell two_delta --table "$work/t.ctab" --domain "$domain" --config "$config" \
    "$@" 2> >(stamp >> "$work/serve.log") > /dev/null &
  server=$!
}

wait_ready() {  # $1 = how many "ready" lines serve.log must hold
  local i
  for i in $(seq 1 200); do
    [ "$(grep -c 'ready on domain' "$work/serve.log" 2>/dev/null)" -ge "$1" ] && return 0
    sleep 0.05
  done
  return 1
}

start_hog() {
  stress-ng --cpu "$cpus" --timeout $((seconds + 10))s > /dev/null 2>&1 &
  hog=$!
  sleep 1
}

stop_hog() {
  [ -n "$hog" ] && kill "$hog" 2>/dev/null && wait "$hog" 2>/dev/null
  hog=""
}

local_run() {  # $1 = plain | rt, $2 = quiet | hog: the loop without DDS
  local sched=()
  [ "$1" = rt ] && sched=(chrt -f 80 taskset -c 0)
  [ "$2" = hog ] && start_hog
  "${sched[@]}" "$ctab_sim" configs/two_delta.yaml --table "$work/t.ctab" --local \
    --seconds "$seconds" --realtime > "$work/local.log" 2>&1
  stop_hog
  local periods collisions
  periods=$(sed -nE 's/.*cycle periods: p50 ([0-9.]+) us, p99 [0-9.]+ us, p99.9 [0-9.]+ us, max ([0-9.]+) us, ([0-9]+ of [0-9]+) over 1.1 ms.*/\1 | \2 | \3/p' "$work/local.log")
  collisions=$(sed -nE 's/.*actual collisions: ([0-9]+).*/\1/p' "$work/local.log")
  if [ -z "$periods" ]; then
    printf "| %-5s | %-5s | local: not run: %s |\n" "$1" "$2" "$(head -1 "$work/local.log")"
  else
    printf "| %-5s | %-5s | local (no DDS) | %s | - | - | - | %s |\n" "$1" "$2" "$periods" "${collisions:-?}"
  fi
}

run() {  # $1 = plain | rt, $2 = quiet | hog
  local serve_rt=() sim_rt=()
  if [ "$1" = rt ]; then
    serve_rt=(--realtime --rt-priority 80 --cpu $((cpus > 1 ? 1 : 0)))
    sim_rt=(--rt-priority 80 --cpu 0)
  fi
  : > "$work/serve.log"
  start_server "${serve_rt[@]}"
  if ! wait_ready 1; then
    printf "| %-5s | %-5s | not run: %s |\n" "$1" "$2" "$(tail -1 "$work/serve.log" | cut -d' ' -f2-)"
    kill "$server" 2>/dev/null; wait "$server" 2>/dev/null; server=""
    return
  fi
  [ "$2" = hog ] && start_hog
  "$ctab_sim" configs/two_delta.yaml --domain "$domain" --config "$config" --seconds "$seconds" \
    --realtime "${sim_rt[@]}" --connect-timeout 10 > "$work/sim.log" 2> >(stamp > "$work/sim.err") &
  sim=$!
  local step k
  step=$(awk -v s="$seconds" -v r="$rounds" 'BEGIN { printf "%.3f", s / (r + 1) }')
  for k in $(seq 1 "$rounds"); do
    sleep "$(awk -v s="$step" 'BEGIN { printf "%.3f", s / 2 }')"
    kill -9 "$server" 2>/dev/null
    wait "$server" 2>/dev/null
    sleep "$(awk -v s="$step" 'BEGIN { printf "%.3f", s / 2 }')"
    start_server "${serve_rt[@]}"
    wait_ready $((k + 1)) || echo "lost_server_bench: server $k did not come back" >&2
  done
  wait "$sim"
  sim=""
  local detect periods safe collisions back
  detect=$(sed -nE 's/.*lost reported ([0-9]+) times, at most ([0-9]+) cycles.*/\2 (\1 reports)/p' "$work/sim.log")
  periods=$(sed -nE 's/.*cycle periods: p50 ([0-9.]+) us, p99 [0-9.]+ us, p99.9 [0-9.]+ us, max ([0-9.]+) us, ([0-9]+ of [0-9]+) over 1.1 ms.*/\1 | \2 | \3/p' "$work/sim.log")
  safe=$(sed -nE 's/.*cycle periods: .*; in the safe state: max ([0-9.]+) us, ([0-9]+ of [0-9]+) over 1.1 ms.*/\1 | \2/p' "$work/sim.log")
  collisions=$(sed -nE 's/.*actual collisions: ([0-9]+).*/\1/p' "$work/sim.log")
  # Pair each "ready" after the first with the first "service back" after it.
  back=$(awk 'FNR == NR { if ($0 ~ /ready on domain/) r[++nr] = $1; next }
              /service back/ { b[++nb] = $1 }
              END { for (i = 2; i <= nr; ++i) { t = ""; for (j = 1; j <= nb; ++j) if (b[j] >= r[i]) { t = b[j]; break }
                      printf "%s%s", (i > 2 ? " / " : ""), (t == "" ? "none" : sprintf("%.1f", (t - r[i]) * 1000)) } }' \
         "$work/serve.log" "$work/sim.err")
  if [ -z "$periods" ]; then
    printf "| %-5s | %-5s | not run: %s |\n" "$1" "$2" "$(grep -m1 'ctab-sim:' "$work/sim.err" | cut -d' ' -f2-)"
  else
    printf "| %-5s | %-5s | %s | %s | %s | %s | %s |\n" "$1" "$2" "${detect:-no report}" "$periods" \
      "${safe:-none | none}" \
      "${back:-?}" "${collisions:-?}"
  fi
  stop_hog
  kill "$server" 2>/dev/null
  wait "$server" 2>/dev/null
  server=""
}

echo "lost_server_bench: ${seconds} s per cell at 1 kHz, $rounds kills per run, $cpus CPUs," \
  "hog: stress-ng --cpu $cpus, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| mode  | load  | detect, cycles | period p50 us | max us | over 1.1 ms | safe-state max us | safe-state over 1.1 ms | back after ready, ms | collisions |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for load in quiet hog; do
  for mode in plain rt; do
    local_run "$mode" "$load"
    run "$mode" "$load"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
