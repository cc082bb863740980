#!/usr/bin/env bash
# How a contacts-only run's rate follows its contacts: runs of 20, 100, 300 and 1,000 steps of
# dem-run's contacts-only set and of the peers' on one benchmark film (one core, the time step
# of the peer inputs), each with its coordination at the end. Without adhesion the film's
# primaries push apart, so that the longer a run, the fewer of its steps have contacts to compute.
# Usage: bench/peer_coordination.sh BUILD_DIR WORK [FILM]
#   WORK: a bench/peers.sh WORK folder (the film FILM.h5 and the peer inputs in.FILM.lig,
#   in.FILM.lmp); FILM default compacted. Environment: STEPS (default "20 100 300 1000"), RUNS
#   (default 3: the median rate), DT (default the peer inputs' time step).
set -euo pipefail
. "$(dirname "$0")/peer_common.sh"
B=$(cd "$1" && pwd)
WORK=$(cd "$2" && pwd)
FILM=${3:-compacted}
STEPS=${STEPS:-20 100 300 1000}
RUNS=${RUNS:-3}
CORES=$(nproc)
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
dt=${DT:-$(awk '$1 == "timestep" {print $2}' "$WORK/in.$FILM.lig")}
# peer CODE STEPS -> "rate coordination" of one run
peer() {
  local ext=$([ "$1" = lmp ] && echo lmp || echo lig)
  peer_input "$WORK/in.$FILM.$ext" "$2" "$dt" "$WORK" > "$T/in"
  (cd "$T" && "$1" -in in -log none 2>&1) | awk -v s="$2" '
    $1 == s && NF == 3 { c = $3 }
    /^Loop time of/ { r = $9 * $12 / $4 }
    END { printf "%.6g %.6g\n", r, c }'
}
ours() {  # STEPS -> "rate coordination"
  "$B/dem-run" run "$WORK/$FILM.h5" --steps "$1" --observe-every "$1" --dt "$dt" \
    --effects hertz,damping,sliding,rolling --table "$T/t.tsv" -o "$T/o.h5" 2>&1 |
    grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{printf "%s ", $1}'
  awk 'NR > 1 { c = $4 } END { print c }' "$T/t.tsv"
}
echo "machine: $CORES cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F); one core; film $FILM, dt $dt s"
echo
echo "| steps | LIGGGHTS particle-steps/s | coordination at the end | LAMMPS | coordination | dem-run contacts only | coordination |"
echo "|---|---|---|---|---|---|---|"
for s in $STEPS; do
  row="| $s |"
  for code in liggghts lmp ours; do
    for r in $(seq "$RUNS"); do
      if [ "$code" = ours ]; then ours "$s"; else peer "$code" "$s"; fi
    done > "$T/runs"
    rate=$(awk '{print $1}' "$T/runs" | median)
    coord=$(awk 'NR == 1 {print $2}' "$T/runs")
    row="$row $(printf '%.3g' "$rate") | $(printf '%.3f' "$coord") |"
  done
  echo "$row"
done
