#!/usr/bin/env bash
# The untiled set again at C = 0 with the window from strain 5: which start is slow?
set -euo pipefail
g="${GRANRHEO:-/work/main/build/granrheo}"
out="${1:-/work/tile/runs}"
nice -n 10 "$g" sweep --I 0.1 --C 0 --K 1e-3 --seeds 1,2,3,4,5,6 --grains 50000 --strain 5 --jobs 2 --quiet \
  --prepare-tile-above 0 --min-transient-strain 5 --dir "$out/untiled-late"
"$g" shift --ref "$out/untiled-late" --new "$out/tiled-late" --may-differ run.simulation.prepare_tile_above --out "$out/late-both"
"$g" shift --ref "$out/untiled-C0" --new "$out/untiled-late" --may-differ run.steady.min_transient_strain --out "$out/untiled-early-late"
echo late2 done
