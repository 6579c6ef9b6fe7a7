#!/usr/bin/env bash
# Soak: one `ctab serve` (configs/two_delta.yaml's default table, loopback)
# under CLIENTS ctab-sim clients at 1 kHz in real time that join and leave:
# each client runs a seeded 20-120 s, then the next one takes its slot, for
# SECONDS in all (default 3600, the hour the target is stated for).
#
#   tests/bench/soak_bench.sh BUILD_DIR [SECONDS] [CLIENTS]
#
# Prints the server's RSS (VmRSS every 10 s; growth from the first sample
# after a 60 s warm-up to the last, and that growth scaled to MiB per hour;
# the same over the second half of the run alone, which tells a warm-up
# that levels off from steady growth; and the lowest sample of each sixth
# of the run, which tells retained memory from the backlog of the moment);
# the clients' reply counts summed over every run (ctab-sim's "replies"
# line, the client library's counts: queries sent, answered in time,
# answered late, and lost = sent - in time - late, a query with no reply
# 100 ms after its client's run); the server's own count of queries
# answered (its stop line); missed deadlines (500 us cycle budget) and
# actual collisions summed over every run; and the per-run query latency
# p50, p99, p99.9 and max (median and worst run). The binaries are copied
# first, so a rebuild during the run does not change them. Bounded: every
# process it starts is stopped at the end. Targets: RSS growth <= 1 MiB
# per hour, 0 lost replies.
#
# Environment: SOAK_CLIENT=light runs tests/bench/soak_client (a plain
# 1 kHz DDS client: two point queries a cycle, no simulated cell, no exact
# model) instead of ctab-sim, so that the clients' own work does not take
# the server's CPU; SOAK_SIM_ARGS, extra flags for every client (ctab-sim:
# for example "--rt-priority 80 --cpu 0", the client library's real-time
# mode; soak_client: for example "--queries 4");
# SOAK_SERVE_ARGS, extra ctab serve flags (for example "--realtime
# --rt-priority 85 --cpu 1"); SOAK_RSS_OUT, a file to keep the RSS samples
# in. Without them, everything runs at normal
# priority: 8 clients at 1 kHz then need more CPU than two shared cores
# give, the server falls behind and most replies come late or not at all.
set -uo pipefail
cd "$(dirname "$0")/../.."
build_dir=${1:?usage: soak_bench.sh BUILD_DIR [SECONDS] [CLIENTS]}
seconds=${2:-3600}
clients=${3:-8}
work=$(mktemp -d)
mkdir "$work/bin"
cp "$build_dir/runtime/tools/ctab" "$build_dir/builder/tools/ctab-build" \
  "$build_dir/runtime/sim/ctab-sim" "$work/bin/" || exit 2
if [ "${SOAK_CLIENT:-sim}" = light ]; then
  cp "$build_dir/tests/bench/soak_client" "$work/bin/" || exit 2
fi
ctab=$work/bin/ctab
ctab_build=$work/bin/ctab-build
ctab_sim=$work/bin/ctab-sim
server=""
sampler=""
cleanup() {
  [ -n "$sampler" ] && kill "$sampler" 2>/dev/null
  jobs -p | xargs -r kill 2>/dev/null
  [ -n "$server" ] && kill "$server" 2>/dev/null
  wait 2>/dev/null
  [ -n "${SOAK_RSS_OUT:-}" ] && cp "$work/rss.txt" "$SOAK_RSS_OUT"
  rm -rf "$work"
}
trap cleanup EXIT
"$ctab_build" build configs/two_delta.yaml -o "$work/t.ctab" --quiet || exit 2
domain=$((100 + $$ % 100))
export CTAB_DDS_TAG="ctab-soak-$$"
dds_config=$PWD/configs/dds-loopback.xml

"$ctab" serve --cell two_delta --table "$work/t.ctab" --domain "$domain" \
  --config "$dds_config" ${SOAK_SERVE_ARGS:-} > "$work/serve.log" 2>&1 &
server=$!
sleep 1
kill -0 "$server" 2>/dev/null || { echo "soak_bench: ctab serve did not start:" >&2; cat "$work/serve.log" >&2; exit 2; }

# RSS sampler: "<seconds since start> <VmRSS kB>" every 10 s.
start=$(date +%s)
(
  while kill -0 "$server" 2>/dev/null; do
    echo "$(($(date +%s) - start)) $(awk '/^VmRSS:/ {print $2}' "/proc/$server/status")"
    sleep 10
  done
) > "$work/rss.txt" &
sampler=$!

echo "soak_bench: $clients clients at 1 kHz joining and leaving for $seconds s (domain $domain), clients: ${SOAK_CLIENT:-sim} ${SOAK_SIM_ARGS:-}, server: ${SOAK_SERVE_ARGS:-plain}, load average $(cut -d" " -f1-3 /proc/loadavg)"
end=$((start + seconds))
run=0
running=0
RANDOM=1  # seeded run lengths
while :; do
  now=$(date +%s)
  left=$((end - now))
  if [ "$left" -ge 5 ] && [ "$running" -lt "$clients" ]; then
    len=$((20 + RANDOM % 101))
    [ "$len" -gt "$left" ] && len=$left
    run=$((run + 1))
    if [ "${SOAK_CLIENT:-sim}" = light ]; then
      "$work/bin/soak_client" configs/two_delta.yaml --domain "$domain" --config "$dds_config" \
        ${SOAK_SIM_ARGS:-} --seconds "$len" --seed "$run" > "$work/sim.$run.log" 2>&1 &
    else
      "$ctab_sim" configs/two_delta.yaml --domain "$domain" --config "$dds_config" \
        ${SOAK_SIM_ARGS:-} --seconds "$len" --realtime --seed "$run" --connect-timeout 10 > "$work/sim.$run.log" 2>&1 &
    fi
    running=$((running + 1))
    continue
  fi
  [ "$running" -eq 0 ] && break
  wait -n 2>/dev/null
  running=$((running - 1))
done
kill "$sampler" 2>/dev/null
wait "$sampler" 2>/dev/null
sampler=""
# The server's count of queries answered is in its stop line.
kill -TERM "$server" 2>/dev/null
wait "$server" 2>/dev/null
server=""
served=$(sed -nE 's/.*stopping \(signal [0-9]+\), (.*)/\1/p' "$work/serve.log")

sum() { sed -nE "$1" "$work"/sim.*.log | awk '{s += $1} END {print s + 0}'; }
replies() { sum "s/.*  replies: ([0-9]+) queries sent, ([0-9]+) answered in time, ([0-9]+) late .*, ([0-9]+) lost \\(.*/\\$1/p"; }
sent=$(replies 1)
on_time=$(replies 2)
late=$(replies 3)
lost=$(replies 4)
with_counts=$(grep -l '^  replies: ' "$work"/sim.*.log | wc -l)
missed=$(sum 's/.*service: ([0-9]+) missed deadlines.*/\1/p')
collisions=$(sum 's/.*actual collisions: ([0-9]+).*/\1/p')
# "median worst" over the runs of one latency figure.
tail_of() {
  sed -nE "s/.*query latency: .*$1 ([0-9.]+) us.*/\\1/p" "$work"/sim.*.log | sort -g |
    awk '{v[NR] = $1} END {if (NR) printf "%s %s", v[int((NR + 1) / 2)], v[NR]; else print "? ?"}'
}
read -r rss_t0 rss0 < <(awk '$1 >= 60 {print; exit}' "$work/rss.txt")
read -r rss_t1 rss1 < <(tail -1 "$work/rss.txt")
echo "  client runs: $run ($with_counts with reply counts), missed deadlines $missed, actual collisions $collisions"
echo "  replies: $sent queries sent, $on_time answered in time, $late late (after the deadline), $lost lost (no reply 100 ms after the run)"
echo "  server: ${served:-no stop line}"
for f in p50 p99 p99.9 max; do
  read -r med worst < <(tail_of "$f")
  printf '  query latency %-5s median run %s us, worst run %s us\n' "$f" "$med" "$worst"
done
if [ -n "${rss0:-}" ] && [ -n "${rss1:-}" ] && [ "$rss_t1" -gt "$rss_t0" ]; then
  awk -v a="$rss0" -v b="$rss1" -v t0="$rss_t0" -v t1="$rss_t1" 'BEGIN {
    printf "  server RSS: %.1f MiB at %d s, %.1f MiB at %d s: %+.2f MiB, %+.2f MiB per hour\n",
      a / 1024, t0, b / 1024, t1, (b - a) / 1024, (b - a) / 1024 * 3600 / (t1 - t0) }'
  read -r rss_th rssh < <(awk -v half="$((rss_t1 / 2))" '$1 >= half {print; exit}' "$work/rss.txt")
  if [ -n "${rssh:-}" ] && [ "$rss_t1" -gt "$rss_th" ]; then
    awk -v a="$rssh" -v b="$rss1" -v t0="$rss_th" -v t1="$rss_t1" 'BEGIN {
      printf "  server RSS, second half: %.1f MiB at %d s, %.1f MiB at %d s: %+.2f MiB, %+.2f MiB per hour\n",
        a / 1024, t0, b / 1024, t1, (b - a) / 1024, (b - a) / 1024 * 3600 / (t1 - t0) }'
  fi
  # The end points follow the backlog of the moment; the lowest sample of
  # each sixth of the run (from 60 s on) is what the server retains.
  awk -v t0="$rss_t0" -v t1="$rss_t1" '$1 >= t0 {
      k = int(6 * ($1 - t0) / (t1 - t0 + 1)); if (!(k in lo) || $2 < lo[k]) lo[k] = $2 }
    END { printf "  server RSS, lowest per sixth of the run:"
          for (k = 0; k < 6; ++k) if (k in lo) printf " %.1f", lo[k] / 1024
          print " MiB" }' "$work/rss.txt"
else
  echo "  server RSS: run too short for a growth figure (needs more than 60 s)"
fi
