#!/usr/bin/env bash
# README command 1: set up everything and run the main job: reproduce the paper
# on the quick profile (data/plans/quick.plan) into out/reproduce. Extra
# arguments go to `granrheo reproduce` (e.g. --profile smoke, --jobs 4,
# --out DIR) and replace these defaults.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/ensure-deps.sh"
"$root/scripts/build.sh"
out="$root/out/reproduce"
defaults=(--profile quick)
for ((i = 1; i <= $#; i++)); do
  case "${!i}" in
    --profile | --profile=* | --plan | --plan=*) defaults=() ;;
    --out) j=$((i + 1)); out="${!j:-$out}" ;;
    --out=*) out="${!i#--out=}" ;;
  esac
done
have_out=0
for a in "$@"; do [[ "$a" == --out || "$a" == --out=* ]] && have_out=1; done
((have_out)) || defaults+=(--out "$out")
status=0
"$root/build/granrheo" reproduce "${defaults[@]}" "$@" || status=$?
if [[ -f "$out/report.html" ]]; then
  echo "report: $out/report.html (and $out/report.md; figures in $out/figures/)"
fi
exit "$status"
