#!/usr/bin/env bash
# Issue 24's overload run, as a stranger ran it: one room of a procedural
# dataset streamed by N concurrent Session calls with a 35 s deadline each,
# against roomcatd with 2 compute threads, in waves of 8, 32, 64, 64, 64.
# Prints per wave: sessions OK / refused / expired, goodput, and how many
# sessions the server answered (its log) against how many clients got an
# answer (a difference is work done for a client that had given up); then the
# server's RSS before the load, after it and after an idle minute.
#
#   tests/bench/overload_measure.sh [BUILD_DIR] [ROOM]      (defaults: build, ki-003)
#
# OVERLOAD_WAVES (default "8 32 64 64 64") and OVERLOAD_DEADLINE_S (default
# 35) change the waves, e.g. to load the server's memory on a machine too
# busy for 35 s deadlines to admit anything.
#
# Loopback only; bounded (five waves). Not part of the test command: the
# figures go to tests/bench/RESULTS.md with the machine's load.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
build=${1:-build}
room=${2:-ki-003}
roomcat=$build/client/roomcat
work=$(mktemp -d /tmp/roomcat-overload.XXXXXX)
pid=""
cleanup() {
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid"; wait "$pid" || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

echo "[overload] dataset and dictionary (procedural, seed 1, 6 rooms per category)"
$roomcat dataset build --preset procedural --seed 1 --rooms-per-category 6 --out "$work/ds" \
  --images generated >/dev/null
$roomcat train --dataset "$work/ds" --test-every 3 --out "$work/dict.pb" >/dev/null
printf 'compute_threads: 2\n' >"$work/c.conf"
$build/server/roomcatd --config "$work/c.conf" --listen 127.0.0.1:0 --db "$work/r.db" \
  >"$work/out" 2>"$work/log" &
pid=$!
for _ in $(seq 1 100); do
  addr=$(sed -n 's/^roomcatd listening on //p' "$work/out")
  [ -n "$addr" ] && break
  sleep 0.1
done
rc() { $roomcat --server "$addr" "$@"; }
version=$(rc dict import "$work/dict.pb" | sed -n 's/^imported as \([^ ]*\).*/\1/p')
rc dict activate "$version" >/dev/null
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status"; }

echo "[overload] $room alone:"
rc load --dataset "$work/ds" --room "$room" --max-images 50 --sessions 1 --concurrency 1 \
  | grep -E "latency|errors"
rss_before=$(rss)
for n in ${OVERLOAD_WAVES:-8 32 64 64 64}; do
  answered_before=$(grep -c "ms after end" "$work/log" || true)
  out=$(rc --deadline "${OVERLOAD_DEADLINE_S:-35}" load --dataset "$work/ds" --room "$room" --max-images 50 \
        --sessions "$n" --concurrency "$n" --duration 600 || true)
  sleep 5  # what the server still finishes after the wave
  answered=$(( $(grep -c "ms after end" "$work/log" || true) - answered_before ))
  ok=$(sed -n 's/^sessions .* started, \([0-9]*\) ok.*/\1/p' <<<"$out")
  echo "[overload] $n streams: $ok ok, server answered $answered;" \
    "$(grep -E '^goodput' <<<"$out" | sed 's/  */ /g')"
  grep -E '^errors' <<<"$out" | sed 's/^/            /'
done
rss_after=$(rss)
sleep 60
echo "[overload] RSS: ${rss_before} kB before, ${rss_after} kB after the waves, $(rss) kB after an idle minute"
