#!/usr/bin/env bash
# Heavy corner replica campaign (issue 9), the exact sweeps of
# tests/validation/test_replicas_corners_heavy.cpp, in seed batches so that a
# stop leaves a balanced set. Binary: ./granrheo (see VERSION).
set -u
cd "$(dirname "$0")"  # the campaign directory, holding ./granrheo (VERSION: fc79f77)
for batch in 1,2,3,4 5,6,7,8 9,10,11,12; do
  for corner in "0.005 0 1e-3" "0.005 10 1e-3" "0.01 0 1e-3" "0.01 10 1e-3" "0.3 10 1e-3" "0.052 2 1e-5"; do
    set -- $corner
    ./granrheo sweep --I $1 --C $2 --K $3 --seeds $batch --grains 400 --strain 5 --quiet --dir campaign/runs
  done
  echo "batch $batch done $(date -u +%T)"
done
echo "all done $(date -u +%T)"
