#!/usr/bin/env bash
# Do other adhesion laws give the paper's rheology at matched C and W?
# (issue 20; dem/README.md, "Adhesion"). Every law pulls off at f0 = C P d;
# beyond the paper's constant force, whose w0 = f0^2/2k ties W = C sqrt(K)/I
# to the stiffness, the others act across a gap and take W from their range.
# So the constant law runs at K = 1e-3 and each other law at K = 2.5e-4 with
# --energy-K 1e-3: its w0 is the constant law's at 1e-3 (a quarter from the
# contact, three quarters across the gap), so every point of the grid has the
# same I, C and W for all four laws. K then differs between the laws, so two
# controls measure what K does on its own: the constant law at 2.5e-4 (same I
# and C, W halved; at the non-cohesive points adhesion hardly acts, so what
# moves there is K's), and the JKR-like law at K = 1e-4 with the same W
# (--energy-K 1e-3): same law, same I, C and W, K 2.5 times smaller.
# Dissipation (the paper's discussion: does W need it?): the constant law at
# K = 1e-3 with restitution 0.2 and 0.8 beside the default 0.5.
#
# The grid spans the paper's regimes (W = C sqrt(1e-3) / I):
#   I = 0.01: C = 0.5 (W 1.6, non-cohesive: C < 1), 4 (W 12.6) and 10 (W 31.6): cohesive-strength
#   I = 0.05: C = 0.5 (W 0.32, non-cohesive), 4 (W 2.5) and 10 (W 6.3): cohesive-energy
#   I = 0.3:  C = 0.5, 4 (W 0.42: non-cohesive, W < 1) and 10 (W 1.05, cohesive-energy)
#
# Usage: scripts/adhesion-laws.sh [OUT_DIR] [extra sweep flags]
# Default OUT_DIR: adhesion-laws (runs in OUT_DIR/runs/<variant>, the reports
# in OUT_DIR/report-*). GRAINS, STRAIN, SEEDS and JOBS override the profile
# (400 grains, strain 5, seeds 1,2,3, 2 jobs: 216 cases, about 45 min on the
# 2-core development VM while other work shared it). A rerun keeps every
# finished case. STEPS (default 50, the step the report ran at; the engine's
# default has been t_c/40 since issue 19) sets --steps-per-collision.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-adhesion-laws}"
shift || true
granrheo="${GRANRHEO:-$here/build/granrheo}"
grains="${GRAINS:-400}"
strain="${STRAIN:-5}"
seeds="${SEEDS:-1,2,3}"
jobs="${JOBS:-2}"
steps="${STEPS:-50}"
grid=(--I 0.01,0.05,0.3 --C 0.5,4,10 --seeds "$seeds" --grains "$grains" --strain "$strain" --jobs "$jobs" --steps-per-collision "$steps" --quiet)

run() {  # variant, then sweep flags
  local name="$1"
  shift
  echo "== $name: $*"
  "$granrheo" sweep "${grid[@]}" "$@" --dir "$out/runs/$name"
}

run constant-K1e-3 --K 1e-3 "$@"
for law in dmt jkr capillary; do
  run "$law-K2.5e-4" --K 2.5e-4 --adhesion-law "$law" --energy-K 1e-3 "$@"
done
run constant-K2.5e-4 --K 2.5e-4 "$@"
run jkr-K1e-4 --K 1e-4 --adhesion-law jkr --energy-K 1e-3 "$@"
for e in 0.2 0.8; do
  run "restitution-$e" --K 1e-3 --restitution "$e" "$@"
done

r="$out/runs"
cmp=("$granrheo" compare-laws --by dir --reference-law constant-K1e-3)
"${cmp[@]}" --dir "$r/constant-K1e-3" --dir "$r/dmt-K2.5e-4" --dir "$r/jkr-K2.5e-4" --dir "$r/capillary-K2.5e-4" \
  --out "$out/report-laws"
"${cmp[@]}" --no-match-W --dir "$r/constant-K1e-3" --dir "$r/constant-K2.5e-4" --out "$out/report-K-constant"
"$granrheo" compare-laws --by dir --reference-law jkr-K2.5e-4 --dir "$r/jkr-K2.5e-4" --dir "$r/jkr-K1e-4" \
  --out "$out/report-K-jkr"
"${cmp[@]}" --dir "$r/constant-K1e-3" --dir "$r/restitution-0.2" --dir "$r/restitution-0.8" \
  --out "$out/report-restitution"
