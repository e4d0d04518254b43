#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, tests/fuzz) in
# build-fuzz/ and runs each for a fixed time. Crashes, leaks, timeouts and
# out-of-memory inputs are written to build-fuzz/fuzz-artifacts/<target>/ and
# make the script fail; turn each into a regression test (tests/fuzz/).
#
#   deploy/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#   targets: carmen_reader r2v_reader config_parser image_intake session_stream
# Environment: CXX/CC (default clang++-14/clang-14 or clang++/clang),
#   FUZZ_BUILD_DIR (default build-fuzz), FUZZ_JOBS (build parallelism, 2),
#   FUZZ_SKIP_BUILD=1 to reuse a build, ROOMCAT_SHARED_DATA (default
#   ../shared/data beside the project root).
# Work corpora live in FUZZ_BUILD_DIR/fuzz-corpus/<target>, seeded from the
# checked-in tests/fuzz/corpus/<target> and, when ../shared/data is present, a
# few real CARMEN logs and r2v plans (read in place, never copied into git).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds=${1:-120}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(carmen_reader r2v_reader config_parser image_intake session_stream)
build=${FUZZ_BUILD_DIR:-build-fuzz}
jobs=${FUZZ_JOBS:-2}

# What the build needs, and clang 14 with its runtimes (libFuzzer, ASan,
# UBSan: libclang-rt-14-dev) unless CXX names another compiler.
if [ -z "${CXX:-}" ]; then bash deploy/install-deps.sh clang-14 libclang-rt-14-dev
else bash deploy/install-deps.sh; fi
pick() { for c in "$@"; do command -v "$c" >/dev/null && { echo "$c"; return; }; done; }
export CXX=${CXX:-$(pick clang++-14 clang++)}
export CC=${CC:-$(pick clang-14 clang)}
case "$CXX" in *clang*) ;; *) echo "[fuzz] libFuzzer needs clang; set CXX (got '$CXX')" >&2; exit 1;; esac

if [ "${FUZZ_SKIP_BUILD:-0}" != 1 ]; then
  echo "[fuzz] configuring $build with $CXX (ASan + UBSan + fuzzer coverage)"; mkdir -p "$build"
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROOMCAT_BUILD_TESTS=ON \
    -DROOMCAT_BUILD_FUZZERS=ON -DROOMCAT_WERROR=OFF >"$build/roomcat.configure.log" 2>&1 \
    || { cat "$build/roomcat.configure.log" >&2; exit 1; }
  cmake --build "$build" -j"$jobs" --target $(printf 'roomcat_fuzz_%s ' "${targets[@]}")
fi

shared=${ROOMCAT_SHARED_DATA:-../shared/data}   # relative to the project root
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=()
for t in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$t"
  artifacts="$build/fuzz-artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  seeds=("tests/fuzz/corpus/$t")
  extra=()
  case "$t" in
    carmen_reader) [ -d "$shared/carmen" ] && extra=(-max_len=16384) && \
      mkdir -p "$build/fuzz-seeds/carmen" && \
      for f in $(ls "$shared"/carmen/*.log.gz 2>/dev/null | head -3); do
        # The first few hundred lines of a real log: long enough for every message type.
        zcat "$f" 2>/dev/null | head -c 16000 >"$build/fuzz-seeds/carmen/$(basename "$f" .gz)" || true
      done && seeds+=("$build/fuzz-seeds/carmen");;
    r2v_reader) [ -d "$shared/r2v/plans" ] && \
      mkdir -p "$build/fuzz-seeds/r2v" && \
      for f in $(ls "$shared"/r2v/plans/* 2>/dev/null | head -20); do cp "$f" "$build/fuzz-seeds/r2v/"; done && \
      seeds+=("$build/fuzz-seeds/r2v");;
    session_stream) export ROOMCAT_FUZZ_SEED_DIR="$build/fuzz-seeds/session"; seeds+=("$ROOMCAT_FUZZ_SEED_DIR")
      mkdir -p "$ROOMCAT_FUZZ_SEED_DIR"; extra=(-max_len=200000 -timeout=60);;
  esac
  echo "[fuzz] $t for ${seconds}s (corpus $corpus, artifacts $artifacts)"
  log="$build/fuzz-$t.log"
  if "$build/tests/fuzz/roomcat_fuzz_$t" "$corpus" "${seeds[@]}" -max_total_time="$seconds" \
       -rss_limit_mb=4096 -timeout=30 "${extra[@]}" -artifact_prefix="$artifacts/" \
       -print_final_stats=1 >"$log" 2>&1; then
    echo "[fuzz] $t: $(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}') runs, no finding"
  else
    echo "[fuzz] $t: FINDING (log $log):" >&2
    grep -E 'ERROR|SUMMARY|Test unit written' "$log" | head -5 >&2
    failed+=("$t")
  fi
  unset ROOMCAT_FUZZ_SEED_DIR
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "[fuzz] findings in: ${failed[*]}" >&2
  exit 1
fi
echo "[fuzz] all ${#targets[@]} targets ran ${seconds}s each without a finding"
