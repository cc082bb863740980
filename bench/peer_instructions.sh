#!/usr/bin/env bash
# Instructions per particle-step of dem-run's three effect sets and of the peers' contacts-only run
# on the same films (callgrind, one core), beside each run's rate on this machine (its own loop
# timer, median of RUNS), and so the instructions each code retires per nanosecond. What a rate
# ratio of bench/peers.sh is made of: more work per particle-step, or the same work retired slower.
# Usage: bench/peer_instructions.sh BUILD_DIR WORK [FILMS]
#   WORK: a bench/peers.sh WORK folder (its films FILM.h5, their data files and the peer inputs
#   in.FILM.lig, in.FILM.lmp); FILMS default "compacted 20k". Needs valgrind.
# Environment: DT, the time step of every run (default the peer inputs' own: bench/peers.sh's
# DT; 5e-15 holds the films' contacts over the run), STEPS, the steps of every run (default the
# peer inputs' own), RUNS (default 3).
# The step's instructions are those of a run of the input's steps less those of a run of 0 steps
# (setup, the first list build and output cancel). One run of each under callgrind: the count
# does not depend on the machine's load; the rates do (run it on an otherwise idle machine).
set -euo pipefail
. "$(dirname "$0")/peer_common.sh"
B=$(cd "$1" && pwd)
WORK=$(cd "$2" && pwd)
FILMS=${3:-compacted 20k}
RUNS=${RUNS:-3}
CODES="liggghts lmp contacts bonded full"
command -v valgrind >/dev/null || { echo "needs valgrind (apt-get install valgrind)" >&2; exit 2; }
CORES=$(nproc)
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
CONTACTS=hertz,damping,sliding,rolling
BONDED=$CONTACTS,bridges,walls
FULL=capillary,solvation,$BONDED
effects() { case $1 in contacts) echo $CONTACTS ;; bonded) echo $BONDED ;; full) echo $FULL ;; esac; }
time_step() { echo "${DT:-$(awk '$1 == "timestep" {print $2}' "$WORK/in.$1.lig")}"; }
# run CODE FILM STEPS [PREFIX...]: one run, its log on stdout
run() {
  local code=$1 film=$2 steps=$3; shift 3
  case $code in
    liggghts | lmp)
      local ext=$([ "$code" = lmp ] && echo lmp || echo lig)
      peer_input "$WORK/in.$film.$ext" "$steps" "$(time_step "$film")" "$WORK" > "$T/in.$film.$code.$steps"
      (cd "$T" && "$@" "$code" -in "in.$film.$code.$steps" -log none 2>&1) ;;
    *)
      "$@" "$B/dem-run" run "$WORK/$film.h5" --steps "$steps" --observe-every "$((steps > 0 ? steps : 1))" \
        --dt "$(time_step "$film")" --effects "$(effects "$code")" \
        -o "$T/o.$film.$code.$steps.h5" 2>&1 ;;
  esac
}
instructions() {  # CODE FILM STEPS -> instructions of the whole run
  local out=$T/cg.$2.$1.$3
  run "$1" "$2" "$3" valgrind --tool=callgrind --callgrind-out-file="$out" >/dev/null
  callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1; exit }'
}
echo "machine: $CORES cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F); one core; dt $(time_step "${FILMS%% *}") s"
echo
echo "| film | code and set | steps | instructions per particle-step | particle-steps/s (median of $RUNS) | instructions per ns |"
echo "|---|---|---|---|---|---|"
# The rates first, on the otherwise idle machine; then the callgrind runs, two at a time.
export -f run instructions effects time_step peer_input
export B WORK T CONTACTS BONDED FULL DT
declare -A RATE
for film in $FILMS; do
  steps=${STEPS:-$(awk '$1 == "run" {print $2}' "$WORK/in.$film.lig")}
  for code in $CODES; do
    RATE[$film,$code]=$(for r in $(seq "$RUNS"); do
      if [ "$code" = liggghts ] || [ "$code" = lmp ]; then run "$code" "$film" "$steps" | peer_rate
      else run "$code" "$film" "$steps" | our_rate; fi
    done | median)
  done
done
for zero in no yes; do  # the long runs first, two at a time
  for film in $FILMS; do
    steps=${STEPS:-$(awk '$1 == "run" {print $2}' "$WORK/in.$film.lig")}
    for code in $CODES; do echo "$code $film $([ $zero = yes ] && echo 0 || echo "$steps")"; done
  done
done | xargs -P 2 -L 1 bash -c 'instructions "$0" "$1" "$2" > "$T/count.$1.$0.$2"'

for film in $FILMS; do
  steps=${STEPS:-$(awk '$1 == "run" {print $2}' "$WORK/in.$film.lig")}
  n=$(awk '/ atoms$/ {print $1}' "$WORK/$film.lmp.data")
  for code in $CODES; do
    name=$(case $code in liggghts) echo "LIGGGHTS contacts" ;; lmp) echo "LAMMPS contacts" ;;
      *) echo "dem-run $code" ;; esac)
    awk -v f="$film" -v c="$name" -v s="$steps" -v n="$n" -v a="$(cat "$T/count.$film.$code.$steps")" \
      -v b="$(cat "$T/count.$film.$code.0")" -v r="${RATE[$film,$code]}" 'BEGIN {
      per = (a - b) / (n * s)
      printf "| %s | %s | %d | %.0f | %.3g | %.2f |\n", f, c, s, per, r, per * r / 1e9 }'
  done
done
