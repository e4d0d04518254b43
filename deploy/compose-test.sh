#!/usr/bin/env bash
# The fleet of deploy/compose.yaml (a registry and two following replicas, as
# containers on their own network) through the faults that need real hosts
# (issue 27):
#   1. docker kill of the replica serving a session: the client (one channel
#      over both replicas' published ports, --attempts) streams it again to
#      the other one and gets the registry's answer;
#   2. docker network disconnect of a replica while the registry retrains:
#      its keepalive notices the cut and it reports itself behind
#      (roomcat_follower_behind 1, upstream_connected 0; seconds measured)
#      while it keeps serving the old version with health SERVING; after
#      docker network connect it serves the new one (seconds measured) and
#      is no longer behind;
#   3. the registry stopped: the replicas keep serving; a replica started
#      meanwhile serves nothing (NOT_SERVING) until the registry returns;
#      started again on its volume: every version is still there and the
#      replicas follow it again.
# Needs the image (deploy/image-test.sh builds roomcat:0.1.0 from the host
# build) and a build for the host CLI (BUILD_DIR overrides build/). Skips
# (exit 0, saying why) where no Docker daemon answers. Removes the project's
# containers, volumes and network on exit, also on failure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
log() { echo "[compose] $*"; }

if ! command -v docker >/dev/null 2>&1 || ! docker info >/dev/null 2>&1; then
  log "SKIP: no Docker daemon answers (docker info failed): the container fleet is not tested"
  exit 0
fi
if ! command -v docker-compose >/dev/null 2>&1; then
  log "installing docker-compose (Debian's Compose tool)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends docker-compose >/dev/null
fi
build=${BUILD_DIR:-build}
roomcat=$build/client/roomcat
image=${ROOMCAT_IMAGE:-roomcat:0.1.0}
export ROOMCAT_IMAGE=$image
[ -x "$roomcat" ] || { echo "[compose] $roomcat missing: run deploy/build.sh first" >&2; exit 2; }
docker image inspect "$image" >/dev/null 2>&1 \
  || { echo "[compose] no image $image: run deploy/image-test.sh first" >&2; exit 2; }

project=roomcat-fleet-$$
work=$(mktemp -d "${TMPDIR:-/tmp}/roomcat-compose.XXXXXX")
# The replicas' config: deploy/k8s/replica.conf plus Prometheus on each
# container's loopback, read through docker exec (reachable while the
# container is cut from the fleet network). The container's uid reads it.
metrics_port=9464
mkdir -m 755 "$work/conf"
{ cat deploy/k8s/replica.conf; echo "metrics_address: \"127.0.0.1:$metrics_port\""; } \
  >"$work/conf/replica.conf"
chmod 644 "$work/conf/replica.conf"
export ROOMCAT_REPLICA_CONF=$work/conf/replica.conf
compose() { docker-compose -f deploy/compose.yaml -p "$project" "$@"; }
client=""
cleanup() {
  local rc=$?
  [ -n "$client" ] && kill "$client" 2>/dev/null || true
  docker rm -f -v "$project-replica3" >/dev/null 2>&1 || true
  compose down -v --remove-orphans >/dev/null 2>&1 || true
  if [ "${COMPOSE_KEEP:-0}" = 1 ]; then log "kept $work"; else rm -rf "$work"; fi
  exit "$rc"
}
trap cleanup EXIT
fail() {
  echo "[compose] FAIL: $*" >&2
  compose logs --no-color --tail 20 >&2 2>&1 || true
  exit 1
}
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
# wait_for SECONDS COMMAND...: polls until COMMAND succeeds.
wait_for() {
  local limit=$1; shift
  local end=$(( $(date +%s) + limit ))
  until "$@"; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.05
  done
}
# Container ids, read once (docker-compose answers slowly); the published
# port from the engine each time (a restarted container may get another).
declare -A ids
cid() { [ -n "${ids[$1]:-}" ] || ids[$1]=$(compose ps -q "$1"); echo "${ids[$1]}"; }
port() { docker port "$(cid "$1")" 50051/tcp | head -1; }
# rc SERVICE ARGS: the host CLI against SERVICE's published port.
rc() { local s=$1; shift; "$roomcat" --server "$(port "$s")" --deadline 600 "$@"; }
# inside SERVICE ARGS: the image's CLI inside SERVICE's container, on its
# loopback (reachable while the container is cut from the fleet network).
inside() { local s=$1; shift; docker exec "$(cid "$s")" roomcat --server 127.0.0.1:50051 --deadline 30 "$@"; }
active_sha() { rc "$1" dict show 2>/dev/null | awk '/^sha256/ { print $2 }'; }
inside_sha() { inside "$1" dict show 2>/dev/null | awk '/^sha256/ { print $2 }'; }
has_sha() { [ "$(active_sha "$1")" = "$2" ]; }
inside_has_sha() { [ "$(inside_sha "$1")" = "$2" ]; }
serving() { "$roomcat" --server "$(port "$1")" --deadline 2 health 2>/dev/null | grep -q '^categorizer *SERVING'; }
# metric SERVICE NAME: the value of gauge NAME in SERVICE's /metrics, read
# inside its container (bash's /dev/tcp: the image has no HTTP client).
metric() {
  docker exec "$(cid "$1")" bash -c "exec 3<>/dev/tcp/127.0.0.1/$metrics_port &&
    printf 'GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n' >&3 && cat <&3" 2>/dev/null \
    | awk -v n="$2" '$1 == n { print $2 + 0 }'
}
behind_is() { [ "$(metric "$1" roomcat_follower_behind)" = "$2" ]; }

log "a dataset and a first dictionary (laser only)"
"$roomcat" dataset build --preset procedural --seed 1 --rooms-per-category 6 --images none \
  --out "$work/ds" >/dev/null
"$roomcat" train --dataset "$work/ds" --test-every 3 --out "$work/d1.pb" >/dev/null

log "up: registry, replica1, replica2 (project $project)"
compose up -d >"$work/up.log" 2>&1 || { cat "$work/up.log" >&2; fail "docker-compose up"; }
wait_for 30 rc registry health >/dev/null || fail "registry never answered"
v1=$(rc registry dict import "$work/d1.pb" | sed -n 's/^imported as \([^ ]*\).*/\1/p')
rc registry dict activate "$v1" >/dev/null
sha1=$(active_sha registry)
for r in replica1 replica2; do
  wait_for 60 has_sha "$r" "$sha1" || fail "$r never took the registry's $v1"
done
log "   both replicas serve $v1 (${sha1:0:12}) across the fleet network"

log "1/3 docker kill of the replica serving a session; the client's retry reaches the other"
# The longest tour, so the session lasts long enough to be killed.
room=$(du -s "$work/ds/rooms"/*/ | sort -rn | head -1 | cut -f2); room=${room%/}
room_id=$(basename "$room")
answer_in() { awk -v id="$room_id" '$1 == id { print $3 }' "$1"; }
rc registry categorize "$room" >"$work/expected.txt" 2>/dev/null || true
expected=$(answer_in "$work/expected.txt")
[ -n "$expected" ] || fail "the registry gave no answer for $room_id"
# A follower of each replica's log (docker logs -f, bounded by timeout)
# names the one that starts the session as soon as it logs it: a laser-only
# session lasts about a second, polling would miss it.
since=$(date +%s)
watchers=()
for r in replica1 replica2; do
  # (The name is written by the group, not after the pipeline: that ends
  # only when docker logs -f does.)
  ( timeout 120 docker logs -f --since "$since" "$(cid "$r")" 2>&1 \
      | { grep -m1 -q ' started on dictionary' && echo "$r" >>"$work/serving"; } ) &
  watchers+=($!)
done
"$roomcat" --server "ipv4:$(port replica1),$(port replica2)" --deadline 600 --attempts 3 \
  categorize "$room" >"$work/failover.txt" 2>&1 &
client=$!
serving_replica=""
session_started() { [ -s "$work/serving" ] && serving_replica=$(head -1 "$work/serving"); }
wait_for 60 session_started || fail "neither replica started the session"
other=replica2; [ "$serving_replica" = replica2 ] && other=replica1
docker kill "$(cid "$serving_replica")" >/dev/null
kill "${watchers[@]}" 2>/dev/null || true
wait "$client" || { client=""; fail "the client did not recover from the killed $serving_replica: $(tail -3 "$work/failover.txt")"; }
client=""
answer=$(answer_in "$work/failover.txt")
[ "$answer" = "$expected" ] || fail "the failed-over session answered '$answer', the registry '$expected'"
if grep -q 'retrying' "$work/failover.txt"; then
  kill_note="kill mid-session -> the retry reached the other replica"
  log "   $serving_replica killed mid-session; the client streamed it again to $other: $answer (registry: $expected)"
else
  kill_note="kill (the session finished before it)"
  log "   (the session on $serving_replica finished before the kill) $answer (registry: $expected)"
fi
compose start "$serving_replica" >/dev/null 2>&1 || fail "restarting $serving_replica"
wait_for 60 has_sha "$serving_replica" "$sha1" || fail "$serving_replica did not follow again after its restart"
log "   $serving_replica restarted, follows the registry again"

log "2/3 replica2 cut from the fleet network while the registry retrains"
network=$(docker inspect -f '{{range $k, $v := .NetworkSettings.Networks}}{{$k}} {{end}}' "$(cid replica2)" | awk '{ print $1 }')
rc registry upload --dataset "$work/ds" --test-every 3 >/dev/null || fail "upload to the registry"
behind_is replica2 0 || fail "replica2, connected and on the registry's version, reports itself behind"
docker network disconnect "$network" "$(cid replica2)"
t_cut=$(now)
# Nothing changed upstream yet: only keepalive can tell the cut.
wait_for 60 behind_is replica2 1 || fail "replica2, cut off, never reported itself behind"
noticed=$(secs "$t_cut" "$(now)")
[ "$(metric replica2 roomcat_follower_upstream_connected)" = 0 ] \
  || fail "replica2, cut off and behind, reports its upstream connected"
log "   replica2 reports itself behind ${noticed} s after the cut (roomcat_follower_behind 1, upstream_connected 0)"
rc registry retrain --from-scratch --activate >"$work/retrain.txt" || fail "retrain on the registry"
sha2=$(active_sha registry)
[ -n "$sha2" ] && [ "$sha2" != "$sha1" ] || fail "the retrain made no new active version"
wait_for 60 has_sha replica1 "$sha2" || fail "replica1 (connected) did not follow the retrain"
inside_has_sha replica2 "$sha1" || fail "replica2, cut off, no longer serves the old version"
inside replica2 health | grep -q '^categorizer *SERVING' || fail "replica2, cut off, stopped serving"
behind_is replica2 1 || fail "replica2, cut off, no longer reports itself behind"
behind_is replica1 0 || fail "replica1 took the new version but reports itself behind"
age=$(metric replica2 roomcat_follower_upstream_contact_age_seconds)
log "   cut off for $(secs "$t_cut" "$(now)") s: replica2 serves the old version (${sha1:0:12}), SERVING and behind (last contact ${age} s ago), replica1 the new (${sha2:0:12})"
docker network connect "$network" "$(cid replica2)"
t_heal=$(now)
wait_for 120 inside_has_sha replica2 "$sha2" || fail "replica2 did not catch up within 120 s of the reconnection"
catchup=$(secs "$t_heal" "$(now)")
log "   reconnected: replica2 serves the new version ${catchup} s later (load $(cut -d' ' -f1-3 /proc/loadavg))"
wait_for 30 has_sha replica2 "$sha2" || fail "replica2's published port does not answer after the reconnection"
wait_for 30 behind_is replica2 0 || fail "replica2 caught up but still reports itself behind"

log "3/3 the registry stopped: the replicas keep serving; started again on its volume"
rc registry dict list | grep '^v' >"$work/versions.before"
compose stop registry >/dev/null 2>&1
for r in replica1 replica2; do
  rc "$r" categorize "$room" >"$work/$r.down.txt" 2>&1 || fail "$r did not answer with the registry down"
  [ -n "$(answer_in "$work/$r.down.txt")" ] || fail "$r gave no answer with the registry down"
  serving "$r" || fail "$r not SERVING with the registry down"
done
log "   registry down: both replicas answered a session and stay SERVING"
# A replica started while the registry is down: it serves nothing until the
# registry returns (liveness SERVING, readiness NOT_SERVING).
ids[replica3]=$project-replica3
docker run -d --name "${ids[replica3]}" --label org.roomcat.test=compose --network "$network" \
  --user 10001:10001 --read-only --tmpfs /tmp --cap-drop ALL \
  -v "$PWD/deploy/k8s/replica.conf:/etc/roomcat/replica.conf:ro" \
  "$image" --config /etc/roomcat/replica.conf >/dev/null || fail "docker run replica3"
wait_for 30 inside replica3 health >/dev/null || fail "replica3 not alive"
inside replica3 health | grep -q '^categorizer *NOT_SERVING' || fail "replica3 SERVING with no upstream"
log "   replica3 started with the registry down: alive, categorizer NOT_SERVING"
compose start registry >/dev/null 2>&1
wait_for 30 rc registry health >/dev/null || fail "registry did not come back"
rc registry dict list | grep '^v' >"$work/versions.after"
diff -u "$work/versions.before" "$work/versions.after" || fail "the registry's versions changed across the restart"
# Resume following: the registry activates v1 again; both replicas follow.
rc registry dict activate "$v1" >/dev/null
for r in replica1 replica2; do
  wait_for 90 has_sha "$r" "$sha1" || fail "$r did not follow the restarted registry"
done
wait_for 90 inside_has_sha replica3 "$sha1" || fail "replica3 did not follow the registry once it returned"
inside replica3 health | grep -q '^categorizer *SERVING' || fail "replica3 not SERVING once the registry returned"
log "   replica3 took the registry's versions once it returned: SERVING"
log "   registry restarted on its volume: $(wc -l <"$work/versions.after") versions, nothing lost; both replicas followed its next activation"
log "PASS: $kill_note; partition -> behind after ${noticed} s, old version served, caught up ${catchup} s after the reconnection; registry down -> replicas serve, a new replica waits NOT_SERVING, restart loses nothing"
