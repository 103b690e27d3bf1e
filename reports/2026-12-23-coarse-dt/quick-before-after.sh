#!/usr/bin/env bash
# The quick profile's constants before (t_c/50, data/reference/quick at 09d85d8^)
# and after (t_c/40, at 09d85d8) the step change: the fit's SEs scaled and
# unscaled, and the unscaled mu_d SEs at a common truth (noise-free mu at the
# mean of the two fits, each file's own mu_se), which depend only on the
# design and the point SEs, not on where one realisation's estimate landed.
# Usage: quick-before-after.sh [granrheo binary]   (run from the repository)
set -euo pipefail
g="${1:-build/granrheo}"
w="$(mktemp -d)"; trap 'rm -rf "$w"' EXIT
git show 09d85d8^:data/reference/quick/measurements.csv > "$w/t_c50.csv"
git show 09d85d8:data/reference/quick/measurements.csv > "$w/t_c40.csv"
row() { grep -E '^\| (mu_d|mu|phi|F0) \| [a-zA-Z]' | awk -F'|' '{gsub(/ /,"",$3); print $3, $4}'; }
for f in t_c50 t_c40; do
  "$g" fit --data "$w/$f.csv" --no-profile 2>/dev/null | row | sed "s/^/$f scaled /"
  "$g" fit --data "$w/$f.csv" --no-profile --absolute-sigma 2>/dev/null | row | sed "s/^/$f unscaled /"
  python3 - "$w/$f.csv" "$w/$f.common.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
mu0, mu2, I0 = 0.2625, 0.94, 0.47  # the mean of the two fits' mu_d constants
for r in rows:
    r["mu"] = repr(mu0 + (mu2 - mu0) / (1 + I0 / float(r["I"])))
out = csv.DictWriter(open(sys.argv[2], "w"), fieldnames=rows[0].keys())
out.writeheader(); out.writerows(rows)
PY
  "$g" fit --data "$w/$f.common.csv" --laws mu_d --no-profile --absolute-sigma 2>/dev/null | row |
    sed "s/^/$f common-truth /"
done
