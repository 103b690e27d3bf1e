#!/usr/bin/env bash
# Per run of the campaign: where steady state began (strain) and the
# preparation's wall time, from each run's log; then the means per set
# and C. Usage: starts.sh RUNS_DIR (holding tiled/ and untiled/)
set -euo pipefail
runs="${1:-/work/tile/runs}"
for set in tiled untiled; do
  for log in "$runs/$set"/logs/*.log; do
    c=$(basename "$log" | sed -E 's/.*_C([0-9.]+)_K.*/\1/')
    s=$(basename "$log" .log | sed -E 's/.*_s([0-9]+)$/\1/')
    start=$(grep -o 'steady from strain [0-9.]*' "$log" | tail -1 | awk '{print $4}')
    wall=$(grep -E '^  wall time' "$log" | tail -1)
    prep=$(echo "$wall" | sed -E 's/.*preparation ([0-9.]+) s.*/\1/')
    echo "$set $c $s $start $prep"
  done
done | awk 'BEGIN { print "set C seed steady_start prepare_s" }
  { print; k = $1 " C=" $2; n[k]++; st[k] += $4; pr[k] += $5 }
  END { for (k in n) printf "mean %s: steady from %.2f strain, preparation %.1f s (%d runs)\n",
        k, st[k] / n[k], pr[k] / n[k], n[k] }'
