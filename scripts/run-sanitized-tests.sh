#!/usr/bin/env bash
# The dem, fitting and app/workflow unit tests (ctest labels dem, fitting, workflow; not the _slow
# ones, nor the two Monte Carlo coverage campaigns, which rerun the fitting
# paths the other fitting tests cover thousands of times: 190 of 740
# CPU-seconds under the sanitizers) built with AddressSanitizer and
# UndefinedBehaviorSanitizer, in
# build-fuzz/ (scripts/configure-sanitized.sh). Any report fails the test
# that triggered it: UBSan is built with -fno-sanitize-recover, ASan aborts
# on its first error, LeakSanitizer runs at each test binary's exit.
# Usage: scripts/run-sanitized-tests.sh [extra ctest args]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/configure-sanitized.sh"
# The target lists the test binaries (tests/CMakeLists.txt), so they build side by side.
cmake --build "$root/build-fuzz" -j"$(nproc)" --target sanitized_unit_tests
export ASAN_OPTIONS="detect_leaks=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
cd "$root/build-fuzz"
ctest -L '^(dem|fitting|workflow)$' -E 'StudentTCoverage|PipelineCoverage' --output-on-failure -j"$(nproc)" --timeout 900 "$@"
