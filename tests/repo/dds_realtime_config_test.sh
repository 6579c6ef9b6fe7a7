#!/usr/bin/env bash
# configs/dds-realtime.xml is configs/dds-loopback.xml plus its "real-time"
# blocks: without its header comment and those blocks it must equal the
# loopback config without its header comment, so the two cannot drift apart
# (a loopback setting missing from the real-time config would reach beyond
# 127.0.0.1 or change the tests' behaviour in real-time runs).
set -euo pipefail
root=${1:?usage: dds_realtime_config_test.sh REPO_ROOT}
strip_header() {  # drops everything up to the end of the first comment
  awk 'done { print; next } /-->/ { done = 1 }' "$1"
}
strip_realtime() {
  awk '/<!-- real-time: begin -->/ { skip = 1 } !skip { print } /<!-- real-time: end -->/ { skip = 0 }'
}
loopback=$(strip_header "$root/configs/dds-loopback.xml")
realtime=$(strip_header "$root/configs/dds-realtime.xml" | strip_realtime)
if [ "$loopback" != "$realtime" ]; then
  echo "configs/dds-realtime.xml differs from configs/dds-loopback.xml outside its real-time blocks:" >&2
  diff <(echo "$loopback") <(echo "$realtime") >&2 || true
  exit 1
fi
grep -q '<Thread name="recv">' "$root/configs/dds-realtime.xml" || { echo "no recv thread settings" >&2; exit 1; }
echo "dds-realtime.xml = dds-loopback.xml + real-time blocks"
