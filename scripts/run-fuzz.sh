#!/usr/bin/env bash
# Build the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/ and run each
# on a copy of its committed seed corpus (tests/fuzz/corpus).
# Usage:
#   scripts/run-fuzz.sh --ci [RUNS]   what CI runs: every committed input once,
#                                     then RUNS (default 20000) mutations from
#                                     a fixed seed; the same commit gives the
#                                     same inputs, so a CI result reproduces.
#   scripts/run-fuzz.sh [SECONDS]     exploration: a random seed for SECONDS
#                                     per target (default 30); add what it
#                                     finds to the corpus as a regression.
# Exit non-zero on any finding; the crashing input is kept in build-fuzz/findings/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ ${1:-} == --ci ]]; then
  budget=(-seed=1 -runs="${2:-20000}"); what="${2:-20000} inputs from seed 1"
else
  budget=(-max_total_time="${1:-30}"); what="${1:-30}s"
fi
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
command -v clang++ >/dev/null || { $SUDO apt-get update -qq; DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang; }
build="$root/build-fuzz"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANRHEO_FUZZ=ON \
  -DGRANRHEO_BUILD_TESTS=OFF -DGRANRHEO_BUILD_BENCH=OFF -DGRANRHEO_NATIVE=OFF -DGRANRHEO_WITH_MPI=OFF >/dev/null
targets=()
for src in "$root"/tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$src" .cpp)"); done
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"
mkdir -p "$build/findings"
status=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  work="$build/corpus/$name"
  rm -rf "$work"; mkdir -p "$work"
  cp "$root/tests/fuzz/corpus/$name"/* "$work"/
  echo "fuzz: $t for $what (corpus: $(ls "$root/tests/fuzz/corpus/$name" | wc -l) inputs)"
  if ! "$build/tests/fuzz/$t" "${budget[@]}" -rss_limit_mb=4096 -timeout=20 \
        -print_final_stats=1 -artifact_prefix="$build/findings/$t-" "$work" >"$build/$t.log" 2>&1; then
    echo "fuzz: $t FOUND A PROBLEM; log: $build/$t.log, inputs: $build/findings/"; tail -40 "$build/$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$t.log" | tail -2
  fi
done
exit $status
