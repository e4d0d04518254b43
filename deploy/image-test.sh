#!/usr/bin/env bash
# The runtime image, built and run for real (issue 27), from the binaries the
# host build already made (deploy/stage-runtime.sh stages them, the
# Dockerfile's ROOMCAT_BINARIES=staged takes them: nothing is compiled twice):
#   1. the base images (deploy/base-image.sh, only when missing) and the image
#      roomcat:0.1.0, its size;
#   2. a container with a named volume for the store: time from `docker run`
#      to liveness SERVING; a dictionary imported and activated through the
#      published port, a room categorized by the host's CLI, the image's own
#      health check command run inside it;
#   3. `docker stop` (SIGTERM): a graceful exit, code 0;
#   4. a new container on the same volume: time from `docker run` to SERVING
#      with the dictionary active, the same dictionary, stopped again (exit 0).
# Skips (exit 0, saying why) where no Docker daemon answers. Removes every
# container, volume and temporary file it made, also on failure.
# Needs a build (deploy/build.sh); BUILD_DIR overrides build/.
# ROOMCAT_DOCKER_NETWORK sets the network of the image build's RUN steps
# (deploy/base-image.sh --check says whether the default bridge reaches the
# Debian mirror).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
log() { echo "[image] $*"; }

if ! command -v docker >/dev/null 2>&1; then
  log "SKIP: no docker command on this machine: the container image is not tested"
  exit 0
fi
if ! docker info >/dev/null 2>&1; then
  log "SKIP: no Docker daemon answers (docker info failed): the container image is not tested"
  exit 0
fi

build=${BUILD_DIR:-build}
roomcat=$build/client/roomcat
image=${ROOMCAT_IMAGE:-roomcat:0.1.0}
for b in "$roomcat" "$build/server/roomcatd"; do
  [ -x "$b" ] || { echo "[image] $b missing: run deploy/build.sh first" >&2; exit 2; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/roomcat-image.XXXXXX")
name=roomcat-image-test-$$
volume=$name-store
containers=()
train_pid=""
cleanup() {
  local rc=$?
  [ -n "$train_pid" ] && kill "$train_pid" 2>/dev/null || true
  for c in "${containers[@]}"; do docker rm -f "$c" >/dev/null 2>&1 || true; done
  docker volume rm -f "$volume" >/dev/null 2>&1 || true
  if [ "${IMAGE_KEEP:-0}" = 1 ]; then log "kept $work"; else rm -rf "$work"; fi
  exit "$rc"
}
trap cleanup EXIT
fail() {
  echo "[image] FAIL: $*" >&2
  for c in "${containers[@]}"; do echo "--- docker logs $c" >&2; docker logs --tail 20 "$c" >&2 2>&1 || true; done
  exit 1
}
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
load() { cut -d' ' -f1-3 /proc/loadavg; }

# A small laser-only dictionary, trained while the image builds.
(
  "$roomcat" dataset build --preset procedural --seed 1 --rooms-per-category 4 --images none \
    --out "$work/ds" >/dev/null 2>"$work/dataset.log"
  "$roomcat" train --dataset "$work/ds" --test-every 3 --out "$work/dict.pb" >"$work/train.log" 2>&1
) &
train_pid=$!

log "1/4 base images and the image $image from the host's build ($build)"
bash deploy/base-image.sh
t_build=$(now)
context=$work/context
mkdir -p "$context/deploy"
cp deploy/Dockerfile deploy/install-deps.sh deploy/stage-runtime.sh "$context/deploy/"
# The runtime base's packages, as the Dockerfile's base-packages stage lists them.
docker run --rm debian:bookworm-slim dpkg-query -W -f='${Package}\n' >"$work/base-packages.txt"
bash deploy/stage-runtime.sh "$build" "$context/staged" "$work/base-packages.txt"
network_args=()
[ -n "${ROOMCAT_DOCKER_NETWORK:-}" ] && network_args=(--network "$ROOMCAT_DOCKER_NETWORK")
previous=$(docker image inspect -f '{{.Id}}' "$image" 2>/dev/null || true)
docker build -q "${network_args[@]}" -f "$context/deploy/Dockerfile" \
  --build-arg ROOMCAT_BINARIES=staged -t "$image" "$context" >"$work/build.log" 2>&1 \
  || { cat "$work/build.log" >&2; fail "docker build"; }
# The image this build replaced, with the layers only it used (its build
# binaries and libraries): each run would otherwise leave about 600 MB behind.
if [ -n "$previous" ] && [ "$previous" != "$(docker image inspect -f '{{.Id}}' "$image")" ]; then
  docker rmi "$previous" >/dev/null 2>&1 || true
fi
# and the build stage's image (untagged, labelled in deploy/Dockerfile).
docker image prune -f --filter label=org.roomcat.stage=build >/dev/null
size_mb=$(docker image inspect -f '{{.Size}}' "$image" | awk '{ printf "%.0f", $1 / 1e6 }')
log "   $image: $size_mb MB (built in $(secs "$t_build" "$(now)") s)"

wait "$train_pid" || { cat "$work/train.log" >&2; train_pid=""; fail "training the test dictionary"; }
train_pid=""

# run NAME: starts a container of the image on the store volume, publishing
# port 50051 on a free loopback port; sets addr.
addr=""
run() {
  containers+=("$1")
  docker run -d --name "$1" --label org.roomcat.test=image -p 127.0.0.1::50051 \
    -v "$volume:/var/lib/roomcat" "$image" >/dev/null || fail "docker run $1"
  addr=$(docker port "$1" 50051/tcp | head -1)
  [ -n "$addr" ] || fail "no published port for $1"
}
rc() { "$roomcat" --server "$addr" --deadline 600 "$@"; }
# wait_health WHAT SECONDS: polls the host CLI's health until WHAT
# (liveness|categorizer) is SERVING.
wait_health() {
  local what=$1 end
  end=$(( $(date +%s) + $2 ))
  until "$roomcat" --server "$addr" --deadline 1 health 2>/dev/null | grep -q "^$what *SERVING"; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.05
  done
}
# stop NAME: docker stop (SIGTERM), checks exit code 0.
stop() {
  docker stop -t 30 "$1" >/dev/null || fail "docker stop $1"
  local code
  code=$(docker inspect -f '{{.State.ExitCode}}' "$1")
  [ "$code" = 0 ] || fail "$1 exited with code $code after SIGTERM"
}

log "2/4 a container on volume $volume: run, liveness, import, activate, categorize"
docker volume create --label org.roomcat.test=image "$volume" >/dev/null
load1=$(load)
t0=$(now)
run "$name-1"
wait_health liveness 60 || fail "liveness never SERVING"
t_live=$(secs "$t0" "$(now)")
log "   docker run -> liveness SERVING: $t_live s (load $load1)"
version=$(rc dict import "$work/dict.pb" | sed -n 's/^imported as \([^ ]*\).*/\1/p')
[ -n "$version" ] || fail "dict import through $addr"
rc dict activate "$version" >/dev/null || fail "dict activate $version"
sha=$(rc dict show | awk '/^sha256/ { print $2 }')
wait_health categorizer 30 || fail "categorizer never SERVING after the activation"
room=$(find "$work/ds/rooms" -mindepth 1 -maxdepth 1 -type d | sort | head -1)
rc categorize "$room" >"$work/categorize.txt" 2>"$work/categorize.err" || { cat "$work/categorize.txt" >&2; fail "categorize"; }
answer=$(awk -v id="$(basename "$room")" '$1 == id { print $3 }' "$work/categorize.txt")
[ -n "$answer" ] || { cat "$work/categorize.txt" >&2; fail "no answer for $(basename "$room")"; }
log "   $version active (${sha:0:12}), $(basename "$room") categorized through the published port: $answer"
docker exec "$name-1" roomcat --server 127.0.0.1:50051 --deadline 3 health >/dev/null \
  || fail "the image's health check command failed inside the container"
log "   the image's HEALTHCHECK command answers inside the container"

log "3/4 docker stop (SIGTERM)"
stop "$name-1"
docker logs "$name-1" 2>&1 | grep -q 'shutting down: health NOT_SERVING' \
  || fail "no graceful shutdown in $name-1's log"
log "   health NOT_SERVING, calls drained, exit code 0"

log "4/4 a new container on the same volume"
load2=$(load)
t0=$(now)
run "$name-2"
wait_health categorizer 60 || fail "the restarted container never served its dictionary"
t_ready=$(secs "$t0" "$(now)")
again=$(rc dict show | awk '/^sha256/ { print $2 }')
[ "$again" = "$sha" ] || fail "active dictionary after the restart is '${again:0:12}', was '${sha:0:12}'"
rc categorize "$room" >"$work/categorize2.txt" 2>"$work/categorize.err" || fail "categorize after the restart"
stop "$name-2"
log "   docker run -> SERVING with $version active: $t_ready s (load $load2); stopped, exit 0"
log "PASS: image $size_mb MB; run -> liveness $t_live s; run -> SERVING with the dictionary $t_ready s"
