#!/usr/bin/env bash
# The test command of the README: installs dependencies if missing (ROS 1
# included: deploy/install-deps.sh --ros), builds
# roomcat (tests and benchmark programs) in build/, runs the whole suite and
# the fleet fault test and the container image test.
# Tests that need ../shared/data skip with a message when it is absent.
# ROOMCAT_WERROR=ON (set by .ci/run) makes our warnings errors; off by default.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# ROS 1 too, so the bridge node (client/ros) is built and its end-to-end
# test runs (without it the test skips).
bash deploy/install-deps.sh --ros
bash deploy/build.sh -DROOMCAT_BUILD_TESTS=ON -DROOMCAT_BUILD_BENCHMARKS=ON \
  -DROOMCAT_WERROR="${ROOMCAT_WERROR:-OFF}"

echo "[test] running the test suite ..."
ctest --test-dir build --output-on-failure -j"$(nproc 2>/dev/null || echo 2)" --timeout 900

# The fleet on loopback: a registry and two following replicas as separate
# processes, kill -9 faults (about 1.5 minutes; deploy/fleet-test.sh).
echo "[test] fleet on loopback (registry + 2 replicas, kill -9 faults) ..."
bash deploy/fleet-test.sh

# The runtime image from this build's binaries, run with a volume, stopped
# and restarted (skips where no Docker daemon answers; deploy/image-test.sh).
echo "[test] the container image (built from this build, nothing compiled again) ..."
bash deploy/image-test.sh
