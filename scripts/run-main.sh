#!/usr/bin/env bash
# README command 1: set up everything and run the main job on its defaults.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/ensure-deps.sh"
"$root/scripts/build.sh"
mkdir -p "$root/out"
exec "$root/build/granrheo" simulate --out "$root/out/default.h5" --csv "$root/out/measurements.csv" "$@"
