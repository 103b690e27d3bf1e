#!/usr/bin/env bash
# One case end to end in both codes (issue 19, item 6). Ours: `granrheo simulate`
# of a whole case (preparation, transient, window, SEs, run file). LAMMPS: as many
# steps of the same scene (granrheo_bench's export of a prepared packing: same
# grains, contact law, dt and shear rate; fixed cell, no barostat, C = 0), stress
# printed as often as we sample it, whole lmp process timed. Both on one thread.
# Usage: tests/bench/end_to_end.sh [BUILD_DIR] [OUT_DIR]; GRAINS, I, STRAIN, SEED, SKIN
set -euo pipefail
build="${1:-build}"
out="${2:-/tmp/granrheo-e2e}"
grains="${GRAINS:-2000}" I="${I:-0.1}" strain="${STRAIN:-10}" seed="${SEED:-1}" skin="${SKIN:-0.6}"
lmp="$(command -v lmp)" || { echo "end_to_end.sh: lmp not on PATH" >&2; exit 2; }
mkdir -p "$out"
lscpu | grep -m1 "Model name" || true

# 1. Ours, the whole case.
start=$(date +%s.%N)
"$build/granrheo" simulate --grains "$grains" --I "$I" --C 0 --K 1e-3 --seed "$seed" --strain "$strain" \
  --threads 1 --quiet --out "$out/ours.h5" > "$out/ours.txt" 2>&1
ours_wall=$(echo "$(date +%s.%N) - $start" | bc)
steps=$(grep -oE '[0-9]+ steps' "$out/ours.txt" | tail -1 | awk '{print $1}')  # preparation + shear
grep -E "steady from|wall time" "$out/ours.txt"

# 2. LAMMPS: the bench writes the scene and prints its parameters.
"$build/tests/bench/granrheo_bench" --grains "$grains" --lammps-grains "$grains" --C 0 --threads 1 \
  --I "$I" --steps 200 --repeats 1 --lammps-skins "$skin" --keep-lammps-files > "$out/bench.txt"
dir=$(sed -nE 's/.*LAMMPS files kept in (.*)$/\1/p' "$out/bench.txt")
deck=$(sed -nE 's/.*deck (.*)$/\1/p' "$out/bench.txt")
p() { sed -nE "s/.* $1 ([-0-9.e+]+)([ ,;].*)?$/\1/p" "$out/bench.txt" | head -1; }
kn=$(p kn) kt=$(p kt) gamman=$(p gamman) gammat=$(p gammat) xmu=$(p xmu) dt=$(p dt)
erate=$(sed -nE 's/.* erate ([-0-9.e+]+)$/\1/p' "$out/bench.txt" | head -1)
thermo=$(python3 -c "print(max(1, round(0.01 / ($erate * $dt))))")  # our sample every 0.01 strain
start=$(date +%s.%N)
( cd "$dir" && OMP_NUM_THREADS=1 "$lmp" -in "$deck" -log none -screen "$out/lammps.txt" -var data scene.data \
    -var kn "$kn" -var kt "$kt" -var gamman "$gamman" -var gammat "$gammat" -var xmu "$xmu" -var dt "$dt" \
    -var erate "$erate" -var skin "$skin" -var warmup 0 -var steps "$steps" -var thermo "$thermo" > /dev/null )
lmp_wall=$(echo "$(date +%s.%N) - $start" | bc)
rm -rf "$dir"
loop=$(grep -E "^Loop time" "$out/lammps.txt" | tail -1)
echo "$loop"
python3 - "$grains" "$steps" "$ours_wall" "$lmp_wall" "$thermo" <<'PY'
import sys
n, steps, ours, lmp, thermo = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
ps = n * steps
print(f"{n} grains, {steps} steps ({ps:.3g} particle-steps), stress every {thermo} steps")
print(f"ours, the whole case:           {ours:7.1f} s  ({ours / ps * 1e9:.1f} ns per particle-step)")
print(f"LAMMPS, the same steps, whole:  {lmp:7.1f} s  ({lmp / ps * 1e9:.1f} ns per particle-step)")
print(f"LAMMPS / ours: {lmp / ours:.2f}")
PY
