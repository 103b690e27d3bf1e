#!/usr/bin/env bash
# Benchmark (not a test): wall time of one sweep grid at --jobs 1 and at
# --jobs 2, paired in ABBA order (1,2 / 2,1 / ...) so that drifting machine load
# hits both alike. Prints each pair's times and speed-up, the median speed-up
# and the ratio of the fastest runs; checks that both give the same
# measurements.csv. On a shared machine, other work steals the second core
# from --jobs 2 only: run it when the machine is otherwise idle.
#
#   tests/bench/sweep_jobs.sh [PAIRS]        (GRANRHEO=path/to/granrheo, default build/granrheo)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${GRANRHEO:-$root/build/granrheo}
pairs=${1:-2}
# 12 small cases (300 grains, strain 2): 1 to 3 s each on one core.
grid=(--I 0.1,0.2,0.3 --C 0,1 --seeds 1,2 --grains 300 --strain 2 --threads 1 --quiet)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Seconds of wall time of one whole sweep into a fresh directory.
timed() {
  local jobs=$1 dir=$tmp/jobs$1_$2
  local t0 t1
  t0=$(date +%s.%N)
  "$bin" sweep "${grid[@]}" --jobs "$jobs" --dir "$dir" >/dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }'
}

echo "granrheo sweep ${grid[*]}"
echo "cores: $(nproc); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-6s %10s %10s %9s\n" pair "jobs 1 (s)" "jobs 2 (s)" speed-up
ratios=()
best1=1e9
best2=1e9
for ((p = 1; p <= pairs; ++p)); do
  if ((p % 2)); then t1=$(timed 1 "$p"); t2=$(timed 2 "$p")
  else t2=$(timed 2 "$p"); t1=$(timed 1 "$p"); fi
  r=$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.2f", a / b }')
  ratios+=("$r")
  best1=$(awk -v a="$best1" -v b="$t1" 'BEGIN { print (b < a) ? b : a }')
  best2=$(awk -v a="$best2" -v b="$t2" 'BEGIN { print (b < a) ? b : a }')
  printf "%-6s %10s %10s %9s\n" "$p" "$t1" "$t2" "$r"
  cmp -s "$tmp/jobs1_$p/measurements.csv" "$tmp/jobs2_$p/measurements.csv" ||
    { echo "jobs 1 and jobs 2 rows differ (pair $p)" >&2; exit 1; }
done
median=$(printf "%s\n" "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
echo "median speed-up (jobs 1 / jobs 2 wall time): $median; rows identical"
echo "fastest jobs 1: $best1 s, fastest jobs 2: $best2 s, ratio $(awk -v a="$best1" -v b="$best2" 'BEGIN { printf "%.2f", a / b }')"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
