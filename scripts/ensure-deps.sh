#!/usr/bin/env bash
# Install the Debian packages granrheo needs, only those that are missing.
set -euo pipefail
packages=(cmake g++ make git pkg-config libeigen3-dev libceres-dev libgsl-dev libhdf5-dev
          libboost-program-options-dev libgtest-dev googletest gnuplot-nox
          libopenmpi-dev openmpi-bin mpi-default-bin  # MPI: mpirun -n R granrheo sweep
          chromium)  # tests only: app.ReportBrowser renders report.html headless
# Optional: LAMMPS for the side-by-side benchmark (GRANRHEO_WITH_LAMMPS=1).
if [[ "${GRANRHEO_WITH_LAMMPS:-0}" == 1 ]]; then packages+=(lammps); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "granrheo: installing missing packages: ${missing[*]}" >&2
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
