#!/usr/bin/env bash
# The runs behind this report (issue 9: run time against error), as they were made at 7252c72.
# One sweep per (I, grains, dt); one run at a time on one thread, so that a run's cost is its
# own. Averaging windows, transient rules and --target-se rules are cut afterwards from the
# stored series by granrheo_pareto, so each run averages for 8 strain (5 for the dt runs).
# Usage: study.sh DIR [granrheo binary]; then
#   build/tests/bench/granrheo_pareto --study DIR --out reports/2026-12-17-pareto --ns-per-particle-step X
set -euo pipefail
dir=$1
bin=${2:-build/granrheo}
mkdir -p "$dir"
sweep() {  # subdirectory, I, then options
  local sub=$1 I=$2
  shift 2
  "$bin" sweep --I "$I" --C 0,5 --K 1e-3 --jobs 1 --threads 1 --quiet --dir "$dir/$sub" "$@"
}
# I = 0.1: 300 to 2000 grains (3 seeds), the reference at 4000 grains, dt = t_c/20 and t_c/100.
for N in 300 400 500 1000 2000; do sweep N$N 0.1 --grains $N --seeds 1,2,3 --strain 8; done
sweep ref 0.1 --grains 4000 --seeds 1 --strain 8
for spc in 20 100; do sweep spc$spc 0.1 --grains 1000 --seeds 1,2 --strain 5 --steps-per-collision $spc; done
# I = 0.01 (ten times the steps per strain): 300 to 1000 grains (3 seeds), the reference at
# 2000 grains (one seed), dt = t_c/20 (one seed; t_c/100 was not run at this I).
for N in 300 400 1000; do sweep N$N 0.01 --grains $N --seeds 1,2,3 --strain 8; done
sweep N2000 0.01 --grains 2000 --seeds 1 --strain 8
sweep spc20 0.01 --grains 1000 --seeds 1 --strain 5 --steps-per-collision 20
