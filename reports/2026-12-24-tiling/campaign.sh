#!/usr/bin/env bash
# Tiled against untiled starts at 50,000 grains (issue 19, item 5): I = 0.1,
# C = 0 and 10, K = 1e-3, 6 seeds, strain 5. The tiled set tiles 16 copies of
# a 3,125-grain tile (--prepare-tile-above 40000: the default threshold, 50,000,
# tiles only above 50,000); the untiled set prepares the whole cell.
set -euo pipefail
g="${GRANRHEO:-/work/main/build/granrheo}"
out="${1:-/work/tile/runs}"
seeds="${SEEDS:-1,2,3,4,5,6}"
for set in tiled:40000 untiled:0; do
  nice -n 10 "$g" sweep --I 0.1 --C 0,10 --K 1e-3 --seeds "$seeds" --grains 50000 --strain 5 --jobs 2 --quiet \
    --prepare-tile-above "${set#*:}" --dir "$out/${set%%:*}"
done
"$g" shift --ref "$out/untiled" --new "$out/tiled" --may-differ run.simulation.prepare_tile_above --out "$out"
echo campaign done
