#!/usr/bin/env bash
# The tiled set again at C = 0 with the window starting no earlier than strain 5
# (--min-transient-strain 5): does the C = 0 shift of F, Z, nc come from a window
# that starts before the copies' structure has relaxed?
set -euo pipefail
g="${GRANRHEO:-/work/main/build/granrheo}"
out="${1:-/work/tile/runs}"
nice -n 10 "$g" sweep --I 0.1 --C 0 --K 1e-3 --seeds 1,2,3,4,5,6 --grains 50000 --strain 5 --jobs 2 --quiet \
  --prepare-tile-above 40000 --min-transient-strain 5 --dir "$out/tiled-late"
mkdir -p "$out/untiled-C0"
for f in "$out"/untiled/I0.1_C0_*.h5; do ln -f "$f" "$out/untiled-C0/"; done
"$g" shift --ref "$out/untiled-C0" --new "$out/tiled-late" \
  --may-differ run.simulation.prepare_tile_above run.steady.min_transient_strain --out "$out/late"
echo late done
