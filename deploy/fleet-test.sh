#!/usr/bin/env bash
# Fleet on loopback (issue 10): one registry roomcatd and two replicas that
# follow it, as separate processes, and the faults an operator worries about:
#   1. a retrain on the registry reaches both replicas (time measured);
#   2. kill -9 of the replica serving a session: the client (one channel
#      over both replicas, --attempts) streams it again to the other one and
#      gets the same answer the registry gives;
#   3. kill -9 of the registry mid-retrain and mid-import: after a restart the
#      store opens, no partial version is visible, every earlier version and
#      training session is still there.
# Bounded: every wait has a timeout; the whole run takes a few minutes.
# Needs a build (deploy/build.sh); BUILD_DIR overrides build/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${BUILD_DIR:-build}
roomcat=$build/client/roomcat
roomcatd=$build/server/roomcatd
for b in "$roomcat" "$roomcatd"; do
  [ -x "$b" ] || { echo "[fleet] $b missing: run deploy/build.sh first" >&2; exit 2; }
done
work=$(mktemp -d /tmp/roomcat-fleet.XXXXXX)
declare -A pids
cleanup() {
  for name in "${!pids[@]}"; do kill -9 "${pids[$name]}" 2>/dev/null || true; done
  if [ "${FLEET_KEEP:-0}" = 1 ]; then echo "[fleet] kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
fail() { echo "[fleet] FAIL: $*" >&2; for f in "$work"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done; exit 1; }
now() { date +%s.%N; }

# start NAME CONFIG_TEXT: starts roomcatd, sets addr[NAME].
declare -A addr
start() {
  local name=$1
  printf '%s\n' "$2" >"$work/$name.conf"
  : >"$work/$name.out"
  "$roomcatd" --config "$work/$name.conf" >"$work/$name.out" 2>>"$work/$name.log" &
  pids[$name]=$!
  for _ in $(seq 1 200); do
    addr[$name]=$(sed -n 's/^roomcatd listening on //p' "$work/$name.out")
    [ -n "${addr[$name]}" ] && return 0
    kill -0 "${pids[$name]}" 2>/dev/null || fail "$name did not start"
    sleep 0.05
  done
  fail "$name did not print its address"
}
rc() { local name=$1; shift; "$roomcat" --server "${addr[$name]}" --deadline 600 "$@"; }
active_sha() { rc "$1" dict show 2>/dev/null | awk '/^sha256/ {print $2}'; }
# wait_for SECONDS COMMAND...: polls until COMMAND succeeds.
wait_for() {
  local limit=$1; shift
  local end=$(( $(date +%s) + limit ))
  until "$@"; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.1
  done
}
same_active() { local want; want=$(active_sha registry); [ -n "$want" ] && [ "$(active_sha "$1")" = "$want" ]; }

echo "[fleet] dataset and a first dictionary"
# Laser only (--images none) keeps each retrain to well under a minute.
"$roomcat" dataset build --preset procedural --seed 1 --rooms-per-category 6 --images none \
  --out "$work/ds" >/dev/null
"$roomcat" train --dataset "$work/ds" --test-every 3 --out "$work/d1.pb" >/dev/null

registry_conf="listen_address: \"127.0.0.1:0\"
database_path: \"$work/registry.db\""
start registry "$registry_conf"
registry_port=${addr[registry]##*:}
registry_conf="listen_address: \"127.0.0.1:$registry_port\"
database_path: \"$work/registry.db\""
v1=$(rc registry dict import "$work/d1.pb" | sed -n 's/^imported as \([^ ]*\).*/\1/p')
rc registry dict activate "$v1" >/dev/null
for r in replica1 replica2; do
  start $r "listen_address: \"127.0.0.1:0\"
database_path: \"$work/$r.db\"
upstream_address: \"${addr[registry]}\"
upstream { initial_backoff_s: 0.2 max_backoff_s: 2 forward_interval_s: 0.5 }"
done
wait_for 30 same_active replica1 || fail "replica1 never took the registry's $v1"
wait_for 30 same_active replica2 || fail "replica2 never took the registry's $v1"
echo "[fleet] registry ${addr[registry]}, replicas ${addr[replica1]} ${addr[replica2]} all on $v1"

echo "[fleet] 1/3 labelled rooms uploaded to replica1 are forwarded; a retrain on the registry reaches both replicas"
uploaded=$(rc replica1 upload --dataset "$work/ds" --test-every 3 | sed -n 's/^uploaded \([0-9]*\) .*/\1/p')
forwarded() {
  local n
  n=$(sed -n 's/.*forwarded \([0-9]*\) training session.*/\1/p' "$work/replica1.log" | awk '{s += $1} END {print s + 0}')
  [ "$n" -ge "$uploaded" ]
}
wait_for 60 forwarded || fail "replica1 did not forward its $uploaded sessions"
echo "[fleet]    replica1 forwarded all $uploaded uploaded sessions to the registry"
t0=$(now)
# The uploaded rooms are the ones d1 was trained on: an incremental retrain
# would have nothing new to learn, so these retrains relearn from scratch.
rc registry retrain --from-scratch --activate >"$work/retrain1.txt" || fail "retrain on the registry"
t1=$(now)
wait_for 60 same_active replica1 || fail "replica1 did not follow the retrain"
wait_for 60 same_active replica2 || fail "replica2 did not follow the retrain"
t2=$(now)
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "[fleet]    retrain %.1f s; new version on both replicas %.2f s after it finished\n", b - a, c - b }'

echo "[fleet] 2/3 kill -9 of the replica serving a session; the client's retry reaches the other"
room=$(find "$work/ds/rooms" -mindepth 1 -maxdepth 1 -type d | sort | head -1)
room_id=$(basename "$room")
# The answer column of `roomcat categorize ROOM_DIR` (id, truth, fused answer, ...).
answer_in() { awk -v id="$room_id" '$1 == id { print $3 }' "$1"; }
rc registry categorize "$room" >"$work/expected.txt" 2>/dev/null || true
expected=$(answer_in "$work/expected.txt")
[ -n "$expected" ] || fail "the registry gave no answer for $room_id"
declare -A sessions_before
for r in replica1 replica2; do sessions_before[$r]=$(grep -c ' started on dictionary' "$work/$r.log" || true); done
# One client over both replicas (gRPC round robin); a session that fails
# with UNAVAILABLE is streamed again (--attempts).
"$roomcat" --server "ipv4:${addr[replica1]},${addr[replica2]}" --deadline 600 --attempts 3 \
  categorize "$room" >"$work/failover.txt" 2>&1 &
client=$!
serving=""
session_started() {
  local r n
  for r in replica1 replica2; do
    n=$(grep -c ' started on dictionary' "$work/$r.log" || true)
    if [ "$n" -gt "${sessions_before[$r]}" ]; then serving=$r; return 0; fi
  done
  return 1
}
wait_for 60 session_started || fail "neither replica started the session"
other=replica2; [ "$serving" = replica2 ] && other=replica1
kill -9 "${pids[$serving]}"; unset "pids[$serving]"
wait "$client" || fail "the client did not recover from the killed $serving: $(tail -3 "$work/failover.txt")"
answer=$(answer_in "$work/failover.txt")
[ "$answer" = "$expected" ] || fail "the failed-over session answered '$answer', the registry '$expected'"
if grep -q 'retrying' "$work/failover.txt"; then
  echo "[fleet]    $serving killed mid-session; the client streamed it again to $other: $answer (registry: $expected)"
else
  echo "[fleet]    (the session on $serving finished before the kill) $answer (registry: $expected)"
fi

echo "[fleet] 3/3 kill -9 of the registry mid-retrain and mid-import"
# kill_registry_during WHAT SECONDS COMMAND...: runs the registry command in
# the background, kill -9s the registry SECONDS later, restarts it on the same
# store and checks that the versions it lists did not change.
kill_registry_during() {
  local what=$1 delay=$2; shift 2
  rc registry dict list | grep '^v' >"$work/versions.before"
  rc registry "$@" >/dev/null 2>&1 &
  local job=$!
  sleep "$delay"
  kill -9 "${pids[registry]}"; unset "pids[registry]"
  wait "$job" || true
  start registry "$registry_conf"
  rc registry dict list | grep '^v' >"$work/versions.after" || fail "store did not open after kill -9 mid-$what"
  diff -u "$work/versions.before" "$work/versions.after" || fail "versions changed across a killed $what"
}
kill_registry_during retrain 1 retrain --from-scratch
# The stored sessions are all there: a retrain on them says what it used,
# the same as before the kill.
rc registry retrain --from-scratch >"$work/retrain2.txt" || fail "retrain after the restart"
before=$(grep -o 'trained on [0-9]* sessions' "$work/retrain1.txt" | tail -1)
after=$(grep -o 'trained on [0-9]* sessions' "$work/retrain2.txt" | tail -1)
[ "$before" = "$after" ] || fail "training data changed across the kill: '$before' vs '$after'"
echo "[fleet]    after the restart the retrain used the same data: $after"
head -c 300000000 /dev/zero >"$work/big.pb"
kill_registry_during import 0.5 dict import "$work/big.pb"
wait_for 30 same_active "$other" || fail "$other lost the registry after its restarts"
echo "[fleet] PASS: versions and sessions intact across kill -9; replicas followed"
