#!/usr/bin/env bash
# Warm against cold starts at quick's slowest corner (issue 19, item 2):
# I = 5e-3 from a donor at I = 0.009 (same C, K, seed), C = 0 and 10, K = 1e-3,
# 12 seeds, 400 grains, strain 5 (the quick cell). The cold set runs both I;
# the warm set starts each I = 5e-3 case from the cold set's I = 0.009 run of
# the same C and seed (simulate --warm-start), with the lower transient floor
# the 2026-12-16 study used (0.3 strain).
set -euo pipefail
g="${GRANRHEO:-/work/main/build/granrheo}"
out="${1:-/work/warm/runs}"
seeds="${SEEDS:-1,2,3,4,5,6,7,8,9,10,11,12}"
nice -n 10 "$g" sweep --I 0.009,0.005 --C 0,10 --K 1e-3 --seeds "$seeds" --grains 400 --strain 5 --jobs 2 --quiet --dir "$out/cold"
mkdir -p "$out/warm"
for C in 0 10; do for s in ${seeds//,/ }; do echo "$C $s"; done; done |
  xargs -P 2 -n 2 sh -c 'f="'"$out"'/warm/I0.005_C$0_K0.001_s$1.h5"; [ -s "$f" ] || nice -n 10 "'"$g"'" simulate --I 0.005 --C $0 --K 1e-3 --seed $1 --grains 400 --strain 5 --threads 1 --quiet --min-transient-strain 0.3 --warm-start "'"$out"'/cold/I0.009_C$0_K0.001_s$1.h5" --out "$f" > "$f.log" 2>&1 || echo "failed C=$0 seed=$1"'
echo campaign done
