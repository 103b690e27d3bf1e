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
# Exit non-zero on any finding (also an HDF5 error stack in a target's log);
# the crashing input is kept in build-fuzz/findings/. Inputs that crash
# libhdf5 itself are kept out of the corpus: tests/fuzz/hdf5_known_crashes/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
ci=0
if [[ ${1:-} == --ci ]]; then
  ci=1; runs="${2:-20000}"
else
  budget=(-max_total_time="${1:-30}"); what="${1:-30}s"
fi
# --ci runs per target where an input is slow (each run_file input is an HDF5
# file written and opened by nine readers): a fraction of RUNS, to keep the
# CI job short.
declare -A ci_runs_divisor=([run_file]=40)
build="$root/build-fuzz"
"$root/scripts/configure-sanitized.sh"
targets=()
for src in "$root"/tests/fuzz/fuzz_*.cpp; do targets+=("$(basename "$src" .cpp)"); done
cmake --build "$build" -j"$(nproc)" --target fuzz_all  # every fuzz_* target, side by side
mkdir -p "$build/findings"
# Leaks inside libhdf5 on corrupt files are not ours (tests/fuzz/lsan.supp).
# libhdf5 mallocs sizes read from a corrupt file (H5C_protect: ~7e18 bytes);
# glibc returns NULL and HDF5 reports an error, which our readers turn into
# an exception. Let ASan return NULL too instead of aborting. Our own code
# allocates with new, whose std::bad_alloc still escapes the harness and is
# reported. (corpus/run_file/regress_hdf5_huge_metadata_alloc.h5)
export ASAN_OPTIONS="allocator_may_return_null=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# True when the log's sanitizer report (or libFuzzer's timeout stack) has
# only libhdf5 (and the sanitizer's own interceptors and HDF5's C++ API)
# above the first frame of our code, and at least one frame inside libhdf5.
inside_libhdf5() {
  awk '/ERROR: AddressSanitizer|runtime error:|ERROR: libFuzzer: timeout/ {on = 1; next}
       on && /^ *#[0-9]+ / {
         if ($0 ~ /granrheo::|LLVMFuzzerTestOneInput/) { print (hdf > 0 && lib == n) ? "yes" : "no"; exit }
         # a timeout stack starts in libFuzzer alarm handler and the signal frame
         if (hdf == 0 && $0 ~ /__sanitizer_print_stack_trace|fuzzer::|libc\.so/) next
         n++; if ($0 ~ /libhdf5|__interceptor_|in H5::/) lib++; if ($0 ~ /libhdf5/) hdf++ }
       END { if (!on) print "no" }' "$1" | grep -q yes
}
status=0
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  work="$build/corpus/$name"
  rm -rf "$work"; mkdir -p "$work"
  cp "$root/tests/fuzz/corpus/$name"/* "$work"/
  seed=1
  if ((ci)); then
    n=$((runs / ${ci_runs_divisor[$name]:-1}))
    budget=(-seed=$seed -runs="$n"); what="$n inputs from seed $seed"
  fi
  echo "fuzz: $t for $what (corpus: $(ls "$root/tests/fuzz/corpus/$name" | wc -l) inputs)"
  ok=1
  while ! "$build/tests/fuzz/$t" "${budget[@]}" -rss_limit_mb=4096 -timeout=20 \
        -print_final_stats=1 -artifact_prefix="$build/findings/$t-" "$work" >"$build/$t.log" 2>&1; do
    # A sanitizer report raised inside libhdf5 itself, below an HDF5 API call
    # of ours (tests/fuzz/hdf5_known_crashes/README.md), is the library's
    # defect on a corrupt file, not ours: it is reported and kept, and in CI
    # the fixed-seed run goes on from the next seed (at most 3 such seeds).
    if ((ci)) && ((seed < 4)) && inside_libhdf5 "$build/$t.log"; then
      echo "fuzz: $t: a crash or hang inside libhdf5 (known class, not ours) at seed $seed; input kept in $build/findings/"
      grep -m1 -A12 -E "ERROR: AddressSanitizer|ERROR: libFuzzer: timeout" "$build/$t.log" | grep -E "^ *#[0-9]+ " | head -8
      seed=$((seed + 1)); budget=(-seed=$seed -runs="$n")
      continue
    fi
    ok=0; break
  done
  if ((!ok)); then
    echo "fuzz: $t FOUND A PROBLEM; log: $build/$t.log, inputs: $build/findings/"; tail -40 "$build/$t.log"
    status=1
  elif grep -q "HDF5-DIAG" "$build/$t.log"; then
    # The readers turn HDF5 errors into exceptions; its own error stack on
    # stderr means one path forgot H5::Exception::dontPrint().
    echo "fuzz: $t let HDF5 print its error stack; log: $build/$t.log"; grep -m1 -B2 -A8 "HDF5-DIAG" "$build/$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$build/$t.log" | tail -2
  fi
done
exit $status
