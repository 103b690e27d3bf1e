#!/usr/bin/env bash
# README command 2: set up everything, build, and run the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/ensure-deps.sh"
"$root/scripts/build.sh"
cd "$root/build"
# Heavy campaigns (label *_heavy, e.g. the corner replica check: ~1 h on 2
# cores) run only with GRANRHEO_HEAVY=1, e.g. GRANRHEO_HEAVY=1 scripts/run-tests.sh -L heavy.
exclude=(-LE _heavy)
[[ "${GRANRHEO_HEAVY:-0}" == 1 ]] && exclude=()
ctest --output-on-failure -j"$(nproc)" --timeout 900 "${exclude[@]}" "$@"
