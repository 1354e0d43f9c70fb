#!/usr/bin/env bash
# The test suite under sanitizers, in a build folder of its own (every library and test instrumented):
#   scripts/sanitize.sh address            AddressSanitizer + UBSan in build-asan/: the default suite (what .ci/run adds)
#   scripts/sanitize.sh thread PROGRAM     ThreadSanitizer in build-tsan/: one test program, with TOPTRAJ_LONG_TESTS=1
# Any report stops the program with a non-zero status (halt on error; leak detection on with ASan).
# Extra arguments after the kind (address) are passed to ctest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
kind="${1:-}"
[ $# -gt 0 ] && shift
case "$kind" in
  address) sanitizers=address,undefined; build="$root/build-asan" ;;
  thread) sanitizers=thread; build="$root/build-tsan" ;;
  *) echo "usage: scripts/sanitize.sh address [CTEST ARGS] | thread TEST_PROGRAM" >&2; exit 2 ;;
esac

"$root/scripts/setup.sh"
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
# -O1 with line tables: sanitizer reports name the line, and the build takes far less than -O3 would. No Python
# extension: an instrumented module in the uninstrumented /usr/bin/python3 aborts every python.test_* ("ASan
# runtime does not come first in initial library list"); the C++ suite covers the library it wraps.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DTOPTRAJ_SANITIZE="$sanitizers" -DTOPTRAJ_BUILD_BENCHMARKS=OFF -DTOPTRAJ_PYTHON=OFF "${launcher[@]}" >/dev/null

export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=1:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
if [ "$kind" = thread ]; then
  program="${1:?scripts/sanitize.sh thread needs a test program, e.g. concurrency_test}"
  cmake --build "$build" --parallel "$(nproc)" --target "$program"
  TOPTRAJ_LONG_TESTS=1 "$build/tests/$program"
else
  cmake --build "$build" --parallel "$(nproc)"
  cd "$build"
  ctest --output-on-failure --parallel "$(nproc)" --label-exclude long "$@"
fi
