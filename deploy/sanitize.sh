#!/usr/bin/env bash
# Sanitizer builds and runs (issue 10). Not part of CI (deploy/test.sh): a
# sanitized build of everything takes longer on two cores than CI's budget.
#
#   deploy/sanitize.sh [asan|tsan|all]        (default all)
#   asan: -DROOMCAT_SANITIZE=address,undefined in build-asan/, the whole test
#         suite (ctest), halting on the first UBSan report;
#   tsan: -DROOMCAT_SANITIZE=thread in build-tsan/, the server tests and the
#         thread-pool tests (the concurrent code), compute threads included;
#         reports are collected, not fatal at once, and sorted by
#         deploy/tsan_summary.py (roomcat code vs library internals).
# Environment: CXX/CC (compiler, default the system one), SANITIZE_JOBS (2),
#   ASAN_BUILD_DIR / TSAN_BUILD_DIR, SANITIZE_CMAKE_ARGS (extra configure
#   arguments, e.g. -DROOMCAT_BUILD_FUZZERS=ON with clang to share the build
#   with deploy/fuzz.sh), SANITIZE_TESTS (ctest -R regex to narrow a run),
#   SANITIZE_TEST_TIMEOUT (seconds per test, default 3600: under ASan each
#   Session test retrains its fixture in its own process).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode=${1:-all}
# What the build needs, and the sanitizer runtimes of the compiler: GCC's
# (libasan8, libubsan1, libtsan2) by default, clang 14's
# (libclang-rt-14-dev) when CXX is a clang.
case "${CXX:-}" in
  *clang*) bash deploy/install-deps.sh clang-14 libclang-rt-14-dev ;;
  *) bash deploy/install-deps.sh libasan8 libubsan1 libtsan2 ;;
esac
jobs=${SANITIZE_JOBS:-2}
read -r -a extra <<<"${SANITIZE_CMAKE_ARGS:-}"

configure() {  # dir sanitizers
  echo "[sanitize] configuring $1 with ROOMCAT_SANITIZE=$2"; mkdir -p "$1"
  # -U: a reused build dir may hold a narrowed or stale ROOMCAT_CORE_AREAS
  # (build-asan had lost baselines); the run means every area of this tree.
  # SANITIZE_CMAKE_ARGS=-DROOMCAT_CORE_AREAS=... still narrows (it comes later).
  cmake -S . -B "$1" -UROOMCAT_CORE_AREAS -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROOMCAT_BUILD_TESTS=ON \
    -DROOMCAT_SANITIZE="$2" -DROOMCAT_WERROR=OFF \
    -DROOMCAT_TEST_TIMEOUT="${SANITIZE_TEST_TIMEOUT:-3600}" "${extra[@]}" >"$1/roomcat.configure.log" 2>&1 \
    || { cat "$1/roomcat.configure.log" >&2; exit 1; }
}

run_asan() {
  local dir=${ASAN_BUILD_DIR:-build-asan}
  configure "$dir" address,undefined
  echo "[sanitize] building $dir (everything; this takes a long while on 2 cores)"
  cmake --build "$dir" -j"$jobs"
  echo "[sanitize] ASan + UBSan: the test suite"
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    ctest --test-dir "$dir" --output-on-failure -j"$jobs" \
      ${SANITIZE_TESTS:+-R "$SANITIZE_TESTS"}
}

run_tsan() {
  local dir=${TSAN_BUILD_DIR:-build-tsan}
  configure "$dir" thread
  echo "[sanitize] building $dir (server and thread-pool tests)"
  cmake --build "$dir" -j"$jobs" --target roomcat_core_common_test roomcat_server_test
  # Every suite of the server test program (read from the binary, so a new
  # suite is never silently left out) plus the thread-pool suites.
  local suites
  suites=$("$dir/tests/server/roomcat_server_test" --gtest_list_tests \
    | sed -n 's/^\([A-Za-z_/0-9]*\)\.$/\1/p' | paste -sd'|')
  [[ -n $suites ]] || { echo "[sanitize] no suites listed by roomcat_server_test" >&2; exit 1; }
  local regex="^(ThreadPool[A-Za-z]*|${suites})\\."
  echo "[sanitize] TSan: server and thread-pool tests: ${SANITIZE_TESTS:-$regex}"
  # Reports go to files (one per test process) and the run goes on past
  # them: with Debian's uninstrumented gRPC a clean TSan run is not possible
  # (deploy/tsan.supp says why), so every report is sorted for review by
  # deploy/tsan_summary.py, and the run fails on any report or test failure.
  local reports; reports=$(realpath -m "$dir/tsan-reports")
  rm -rf "$reports"; mkdir -p "$reports"
  local rc=0
  TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=0:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$PWD/deploy/tsan.supp:log_path=$reports/tsan} \
    ctest --test-dir "$dir" --output-on-failure -j1 \
      -R "${SANITIZE_TESTS:-$regex}" || rc=$?
  shopt -s nullglob
  local logs=("$reports"/tsan.*)
  if ((${#logs[@]})); then
    python3 deploy/tsan_summary.py "${logs[@]}" | tee "$reports/summary.txt"
    echo "[sanitize] TSan reports: $reports/ (summary.txt)" >&2
    exit 1
  fi
  ((rc == 0)) || exit "$rc"
}

case "$mode" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: deploy/sanitize.sh [asan|tsan|all]" >&2; exit 2 ;;
esac
echo "[sanitize] $mode: done, no sanitizer report"
