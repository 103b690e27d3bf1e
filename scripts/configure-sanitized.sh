#!/usr/bin/env bash
# Configure build-fuzz/: clang, our code under AddressSanitizer and
# UndefinedBehaviorSanitizer (plus libFuzzer's coverage hooks). Shared by
# scripts/run-fuzz.sh and scripts/run-sanitized-tests.sh, so that the
# instrumented libraries are built once for both. Installs clang if missing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
command -v clang++ >/dev/null || { $SUDO apt-get update -qq; DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang; }
CC=clang CXX=clang++ cmake -S "$root" -B "$root/build-fuzz" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANRHEO_FUZZ=ON \
  -DGRANRHEO_BUILD_TESTS=ON -DGRANRHEO_BUILD_BENCH=OFF -DGRANRHEO_NATIVE=OFF -DGRANRHEO_WITH_MPI=OFF >/dev/null
