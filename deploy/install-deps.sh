#!/usr/bin/env bash
# Installs exactly the Debian 12 packages roomcat needs to build, test and run.
# Idempotent: packages already installed are left alone. Must run as root (or
# with sudo available). Fails loudly, naming the package, if one is missing.
# Extra arguments are more packages to install the same way (deploy/fuzz.sh,
# deploy/sanitize.sh: clang and its sanitizer runtimes). --ros adds Debian's
# ROS 1 packages the bridge node and its end-to-end test need (client/ros/).
#   deploy/install-deps.sh [--ros] [PACKAGE...]
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config git ca-certificates
  # RPC and serialization
  libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libssl-dev zlib1g-dev libc-ares-dev libre2-dev libsystemd-dev
  # the method
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  # storage, logging
  libsqlite3-dev libspdlog-dev libfmt-dev
  # metrics
  prometheus-cpp-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # the black-box suite (tests/blackbox): Python stubs generated from proto/
  python3-grpcio python3-protobuf
  # the Python client (client/python): rooms as numpy arrays
  python3-numpy
  # deploy/check-k8s.py reads the rendered manifests and compose.yaml
  python3-yaml
)

# ROS 1 (Noetic-era, as Debian 12 ships it): roscpp, the message headers,
# gencpp for roomcat_msgs, and roscore + rosbag play for the end-to-end test.
ROS_PACKAGES=(
  libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libtf2-msgs-dev libtf2-ros-dev
  libstd-srvs-dev libdiagnostic-msgs-dev libstd-msgs-dev
  ros-message-generation catkin python3-genmsg python3-gencpp ros-std-msgs python3-std-srvs
  ros-core
)

if [ "${1:-}" = --ros ]; then
  shift
  PACKAGES+=("${ROS_PACKAGES[@]}")
fi
PACKAGES+=("$@")

log() { echo "[install-deps] $*"; }

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  log "all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO="sudo"; else
    log "ERROR: not root and no sudo; cannot install: ${missing[*]}" >&2; exit 1
  fi
fi

log "installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
for p in "${missing[@]}"; do
  if ! apt-cache show "$p" >/dev/null 2>&1; then
    log "ERROR: package '$p' is not available from the configured apt sources" >&2
    exit 1
  fi
done
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

for p in "${missing[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    log "ERROR: package '$p' did not install" >&2
    exit 1
  fi
done
log "done"
