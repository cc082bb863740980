#!/usr/bin/env bash
# Strong scaling of dem-run across MPI ranks on one machine: a deposited film of 100,000 primaries,
# `dem-run run` for STEPS steps, the stage's own rate (particle-steps/s, setup excluded), median of
# REPEATS runs, configurations alternated run by run. Needs the MPI build:
#   cmake -S . -B build-mpi -DFILMDEM_MPI=ON && cmake --build build-mpi -j
#   bench/mpi_scaling.sh build-mpi [STEPS] [REPEATS]
set -euo pipefail
B=${1:-build-mpi}
STEPS=${2:-1000}
REPEATS=${3:-3}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=passive
FILM=${FILM:-$T/f100k.h5}
[ -f "$FILM" ] || "$B/deposit" --primaries 100000 --box 8.94e-7,8.94e-7 --seed 5 -q -o "$FILM"
rate() { grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{print $1}'; }
median() { sort -g | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
declare -A R
# 2x1: the defaults (columns re-cut by list work, threshold 1.1); 2x1t: re-cut by feedback on the
# measured compute time (--rebalance-by time --rebalance-threshold 1.05).
configs="1x1 1x2 2x1 2x1t"
for r in $(seq "$REPEATS"); do
  for c in $configs; do
    ranks=${c%x*} threads=${c#*x} extra=()
    [ "${threads%t}" != "$threads" ] && extra=(--rebalance-by time --rebalance-threshold 1.05)
    threads=${threads%t}
    if [ "$ranks" = 1 ]; then
      out=$(OMP_NUM_THREADS=$threads "$B/dem-run" run "$FILM" --steps "$STEPS" -o "$T/o.h5" 2>&1)
    else
      out=$(OMP_NUM_THREADS=$threads mpirun --oversubscribe --bind-to core -np "$ranks" \
        "$B/dem-run" run "$FILM" --steps "$STEPS" "${extra[@]}" -o "$T/o.h5" 2>&1)
      echo "$out" | grep "ranks (" | sed "s/^/# $c /" >&2
    fi
    R[$c]="${R[$c]:-} $(echo "$out" | rate)"
  done
done
m11=$(echo ${R[1x1]} | tr ' ' '\n' | median)
echo "| ranks x threads | particle-steps/s (median of $REPEATS) | speed-up vs 1 x 1 | efficiency | efficiency, median over rounds | runs |"
echo "|---|---|---|---|---|---|"
for c in $configs; do
  m=$(echo ${R[$c]} | tr ' ' '\n' | median)
  # Each run against the 1 x 1 run of its own round: the machine's speed drifts over minutes.
  paired=$(paste <(echo ${R[$c]} | tr ' ' '\n') <(echo ${R[1x1]} | tr ' ' '\n') |
    awk -v c="$c" '{split(c,p,"x"); n=p[1]*(p[2]+0); print $1/$2/n}' | median)
  awk -v c="$c" -v m="$m" -v b="$m11" -v q="$paired" -v all="${R[$c]}" 'BEGIN{split(c,p,"x");
    n=p[1]*(p[2]+0); printf "| %s | %.3g | %.2f | %.0f%% | %.0f%% | %s |\n", c, m, m/b, 100*m/b/n,
    100*q, all}'
done
m12=$(echo ${R[1x2]} | tr ' ' '\n' | median)
for c in 2x1 2x1t; do
  m=$(echo ${R[$c]} | tr ' ' '\n' | median)
  awk -v c="$c" -v a="$m" -v b="$m12" 'BEGIN{printf "%s against 1 rank x 2 threads: %.0f%%\n", c, 100*a/b}'
done
