#!/usr/bin/env bash
# Instructions executed by the engine's parts, two dem-run binaries on the same film and effect
# sets (callgrind, one thread): a count that does not depend on what else the machine runs, beside
# bench/paired.sh's wall-clock rates, which do. Needs valgrind (Debian: apt-get install valgrind).
# Usage: bench/instructions.sh OLD_DEM_RUN NEW_DEM_RUN FILM.h5 [STEPS]
# Environment: SETS (effect sets separated by spaces; default contacts-only, bonded, full).
set -euo pipefail
OLD=$1 NEW=$2 FILM=$3
STEPS=${4:-100}
SETS=${SETS:-hertz,damping,sliding,rolling hertz,damping,sliding,rolling,bridges,walls capillary,solvation,hertz,damping,sliding,rolling,bridges,walls}
command -v valgrind > /dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 2; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# Millions of instructions per part: pair loop, list build, integration, per-particle sums and
# walls (the compiler may inline one into the other), bridges, and the whole run (setup and
# output included).
parts() {
  OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$T/cg" "$1" run "$FILM" \
    --steps "$STEPS" --observe-every "$STEPS" --effects "$2" -o "$T/o.h5" > /dev/null 2>&1
  callgrind_annotate "$T/cg" 2> /dev/null | awk '
    /PROGRAM TOTALS/ { gsub(",", "", $1); total = $1 }
    /^ *[0-9,]+ / && !/PROGRAM TOTALS/ {
      n = $1; gsub(",", "", n)
      if ($0 ~ /pair_forces</) p["pair"] += n
      else if ($0 ~ /build_neighbours|NeighbourList::build|CellList/) p["build"] += n
      else if ($0 ~ /Engine::step\(|kick_drift|FreeMotion::kick|RigidMotion::kick/) p["step"] += n
      else if ($0 ~ /compute_forces|wall_forces/) p["sums"] += n
      else if ($0 ~ /bridge_forces|bridge_block/) p["bridges"] += n
    }
    END { printf "%.1f %.1f %.1f %.1f %.1f %.1f\n", p["pair"] / 1e6, p["build"] / 1e6,
          p["step"] / 1e6, p["sums"] / 1e6, p["bridges"] / 1e6, total / 1e6 }'
}
echo "film: $FILM, $STEPS steps, one thread; millions of instructions (callgrind), $(date -u +%F)"
echo
echo "| effects | part | before | after | after / before |"
echo "|---|---|---|---|---|"
names=(pair-loop list-build integration "sums and walls" bridges "whole run")
for set in $SETS; do
  read -r -a a <<< "$(parts "$OLD" "$set")"
  read -r -a b <<< "$(parts "$NEW" "$set")"
  for k in 0 1 2 3 4 5; do
    awk -v s="$set" -v n="${names[$k]}" -v x="${a[$k]}" -v y="${b[$k]}" \
      'BEGIN { if (x > 0) printf "| %s | %s | %.1f | %.1f | %.3f |\n", s, n, x, y, y / x }'
  done
done
