#!/usr/bin/env bash
# Builds and runs the test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan/), or the threaded tests under ThreadSanitizer (--thread, build-tsan/).
# Sanitized code runs 5–10 times slower: the tests wait on events and on twin time, and
# BALLPLATE_TIME_SCALE stretches the few wall-clock ceilings they keep.
# Usage: bash tools/sanitize.sh [--thread] [extra ctest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
mode=address
if [ "${1:-}" = "--thread" ]; then
  mode=thread
  shift
fi
if [ "$mode" = address ]; then
  build=build-asan
  # float-cast-overflow is not part of GCC's "undefined": a double outside int's range cast to
  # int (a channel of 1e10 in a file) must fail the run too.
  flags="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer"
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
  export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  tests=()
  targets=()
else
  build=build-tsan
  flags="-fsanitize=thread -fno-omit-frame-pointer"
  export TSAN_OPTIONS="halt_on_error=0:second_deadlock_stack=1:suppressions=$PWD/tools/tsan.supp"
  # The threaded parts: the mailbox and parameter box, the loop service and its safety paths,
  # and the serial rig's link thread. Not the window: Debian's Qt is not built with TSan and
  # its QMutex and QThread::wait() synchronise on futexes TSan cannot see, so every object the
  # loop thread touched reads as a race when the window is destroyed.
  tests=(-R "LatestMailbox|ParameterBox|LoopService|LoopSafety|SerialRig")
  targets=(--target config_tests pipeline_tests hil_tests ballplate firmware)
fi
export BALLPLATE_TIME_SCALE="${BALLPLATE_TIME_SCALE:-8}"
# QtTest ends a test function after 300 s of its own: stretch that as well.
export QTEST_FUNCTION_TIMEOUT="$((300000 * BALLPLATE_TIME_SCALE))"
mkdir -p "$build"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_SHARED_LINKER_FLAGS="$flags" \
  -DBALLPLATE_TEST_TIMEOUT_SCALE="$BALLPLATE_TIME_SCALE" > "$build/configure.log"
cmake --build "$build" "${targets[@]}"
ctest --test-dir "$build" --output-on-failure -j2 --timeout 900 "${tests[@]}" "$@"
