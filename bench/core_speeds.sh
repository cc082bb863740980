#!/usr/bin/env bash
# What each core of this machine delivers when all are busy: one serial dem-run pinned to each
# core, all at once, then each alone; REPEATS rounds, medians. A static decomposition (MPI ranks
# with equal work) runs at the pace of the slowest core under load; threads that take each
# other's chunks get the sum. Needs taskset (util-linux) and a film (FILM, default: deposits one
# of 100,000 primaries).
#   bench/core_speeds.sh build [STEPS] [REPEATS]
set -euo pipefail
B=${1:-build}
STEPS=${2:-400}
REPEATS=${3:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
FILM=${FILM:-$T/f100k.h5}
[ -f "$FILM" ] || "$B/deposit" --primaries 100000 --box 8.94e-7,8.94e-7 --seed 5 -q -o "$FILM"
CORES=$(nproc)
rate() { grep -o '([0-9.e+]* particle-steps/s)' "$1" | tr -d '(' | awk '{print $1}'; }
median() { sort -g | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
declare -A BUSY ALONE
for r in $(seq "$REPEATS"); do
  for c in $(seq 0 $((CORES - 1))); do
    OMP_NUM_THREADS=1 taskset -c "$c" "$B/dem-run" run "$FILM" --steps "$STEPS" -o "$T/o$c.h5" \
      2>"$T/e$c" &
  done
  wait
  for c in $(seq 0 $((CORES - 1))); do BUSY[$c]="${BUSY[$c]:-} $(rate "$T/e$c")"; done
  for c in $(seq 0 $((CORES - 1))); do
    OMP_NUM_THREADS=1 taskset -c "$c" "$B/dem-run" run "$FILM" --steps "$STEPS" -o "$T/o.h5" \
      2>"$T/e"
    ALONE[$c]="${ALONE[$c]:-} $(rate "$T/e")"
  done
done
echo "| core | particle-steps/s, all cores busy (median of $REPEATS) | alone | runs, all busy |"
echo "|---|---|---|---|"
for c in $(seq 0 $((CORES - 1))); do
  b=$(echo ${BUSY[$c]} | tr ' ' '\n' | median)
  a=$(echo ${ALONE[$c]} | tr ' ' '\n' | median)
  printf "| %s | %.3g | %.3g | %s |\n" "$c" "$b" "$a" "${BUSY[$c]}"
done
