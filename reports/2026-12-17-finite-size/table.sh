#!/usr/bin/env bash
# The finite-size table from the sweeps' measurements.csv: one row per (I, C), mu and phi with
# their SEs per cell size, and each size's difference from the largest in units of the combined SE.
# usage: table.sh DIR...   (each a 'granrheo sweep --grains N' directory, or any directory with a
# measurements.csv; only cases measured at three sizes or more are listed)
set -euo pipefail
awk -F, '
  FNR == 1 { for (k = 1; k <= NF; ++k) col[$k] = k; file++; next }
  { key = $col["I"] " " $col["C"]; n = $col["grains"]; sizes[n] = 1; keys[key] = 1
    if (!((key, n) in mu)) count[key]++
    mu[key, n] = $col["mu"]; mus[key, n] = $col["mu_se"]; ph[key, n] = $col["phi"]; phs[key, n] = $col["phi_se"] }
  END {
    m = 0; for (n in sizes) s[++m] = n + 0
    for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (s[j] < s[i]) { t = s[i]; s[i] = s[j]; s[j] = t }
    big = s[m]
    printf "0 0 0 | I | C | quantity |"; for (i = 1; i <= m; ++i) printf " %d grains |", s[i]; printf " z vs %d grains |\n", big
    printf "0 0 1 |---|---|---|"; for (i = 1; i <= m + 1; ++i) printf "---|"; printf "\n"
    for (key in keys) {
      if (count[key] < 3) continue  # a case of one file only (e.g. the rest of a profile)
      split(key, ic, " ")
      for (q = 1; q <= 2; ++q) {
        printf "1 %s %s%d | %s | %s | %s |", ic[1], ic[2], q, ic[1], ic[2], q == 1 ? "mu" : "phi"
        for (i = 1; i <= m; ++i) {
          v = q == 1 ? mu[key, s[i]] : ph[key, s[i]]; e = q == 1 ? mus[key, s[i]] : phs[key, s[i]]
          if (v == "") printf " - |"; else printf " %.4f ± %.4f |", v, e
        }
        z = ""
        for (i = 1; i < m; ++i) {
          v = q == 1 ? mu[key, s[i]] : ph[key, s[i]]; e = q == 1 ? mus[key, s[i]] : phs[key, s[i]]
          V = q == 1 ? mu[key, big] : ph[key, big]; E = q == 1 ? mus[key, big] : phs[key, big]
          if (v != "" && V != "") z = z sprintf("%s%+.1f", z == "" ? "" : ", ", (v - V) / sqrt(e * e + E * E))
        }
        printf " %s |\n", z
      }
    }
  }' "${@/%//measurements.csv}" | sort -k1,1n -k2,2g -k3,3g | cut -d' ' -f4-
