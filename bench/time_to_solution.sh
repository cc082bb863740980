#!/usr/bin/env bash
# Wall-clock time of one full compaction branch of the paper workflow: its elastic 15 GPa scene
# on its SCALE=small film (2,344 primaries in a 250 x 250 nm box, 37,500 per square micrometre;
# SCALE=medium in the environment runs the 6,000-primary 400 nm film instead):
# deposit, equilibrate, one descent to 3.4 MPa writing the six pressures' branches on the way,
# release of the 3.4 MPa branch. Usage: bench/time_to_solution.sh [BUILD_DIR] [THREADS]
# Prints each stage's seconds and steps and the total.
set -euo pipefail
B=$(cd "${1:-build}" && pwd)
THREADS=${2:-0}
HERE=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
stage() {  # name target
  local t0 t1
  t0=$(date +%s.%N)
  make -s -C "$HERE/workflows/paper" BIN="$B" OUT="$T" SCALE="${SCALE:-small}" VARIANTS=elastic15 THREADS="$THREADS" "$T/$2" >/dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" -v n="$1" 'BEGIN{printf "| %s | %.1f |", n, b - a}'
}
steps() { h5dump -d /observables/kinetic_energy/step "$1" 2>/dev/null | grep -o '[0-9]\+' | tail -1; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F); threads ${THREADS/#0/all}"
echo
echo "| stage | seconds | last step |"
echo "|---|---|---|"
s=$(date +%s.%N)
stage deposit film.h5; echo " |"
stage equilibrate eq_elastic15.h5; echo " $(steps "$T/eq_elastic15.h5") |"
stage "compact (0.4-3.4 MPa)" compact_elastic15.stamp; echo " $(steps "$T/compact_elastic15_3.4.h5") |"
stage "release (3.4 MPa)" release_elastic15_3.4.h5; echo " $(steps "$T/release_elastic15_3.4.h5") |"
awk -v a="$s" -v b="$(date +%s.%N)" 'BEGIN{printf "| total | %.1f | |\n", b - a}'
