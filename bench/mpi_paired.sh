#!/usr/bin/env bash
# Two MPI builds of dem-run on the same film, alternated run by run: `dem-run run` on a deposited
# film of 100,000 primaries (the full model of a run stage: contacts, adhesion table, bridges) for
# STEPS steps on 1 rank and on 2 ranks x 1 thread. Prints per build and configuration the median
# rate (particle-steps/s, the stage's own timing, setup excluded) with its range, the time per
# step, and on 2 ranks the time per list build spent in redistribution (the run's report); then
# the new build's rate over the old one's, each run against the old run of its own round.
#   bench/mpi_paired.sh OLD_BUILD NEW_BUILD [STEPS] [REPEATS]   (RANKS="1 2" by default)
set -euo pipefail
OLD=$1
NEW=$2
STEPS=${3:-1000}
REPEATS=${4:-5}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=passive
export OMP_NUM_THREADS=1
FILM=${FILM:-$T/f100k.h5}
[ -f "$FILM" ] || "$NEW/deposit" --primaries 100000 --box 8.94e-7,8.94e-7 --seed 5 -q -o "$FILM"
median() { sort -g | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
range() { sort -g | awk 'NR==1{lo=$1} {hi=$1} END{printf "%.3g-%.3g", lo, hi}'; }
for r in $(seq "$REPEATS"); do
  for b in old new; do
    B=$OLD
    [ $b = new ] && B=$NEW
    for ranks in ${RANKS:-1 2}; do
      if [ $ranks = 1 ]; then
        out=$("$B/dem-run" run "$FILM" --steps "$STEPS" -o "$T/o.h5" 2>&1)
      else
        out=$(mpirun --oversubscribe --bind-to core -np 2 "$B/dem-run" run "$FILM" \
          --steps "$STEPS" -o "$T/o.h5" 2>&1)
        echo "$out" | grep -o '[0-9.e+]* ms per build in redistribution' | awk '{print $1}' \
          >> "$T/build_${b}_$ranks"
      fi
      echo "$out" | grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{print $1}' \
        >> "$T/rate_${b}_$ranks"
    done
  done
done
echo "| build | ranks | particle-steps/s (median, range; $REPEATS runs) | ms per step | ms per build in redistribution (median, range) |"
echo "|---|---|---|---|---|"
for b in old new; do
  for ranks in ${RANKS:-1 2}; do
    m=$(median < "$T/rate_${b}_$ranks")
    build="-"
    [ -s "$T/build_${b}_$ranks" ] && build="$(median < "$T/build_${b}_$ranks") ($(range < "$T/build_${b}_$ranks"))"
    awk -v b=$b -v r=$ranks -v m="$m" -v rg="$(range < "$T/rate_${b}_$ranks")" -v bu="$build" \
      'BEGIN{printf "| %s | %d | %.3g (%s) | %.2f | %s |\n", b, r, m, rg, 1e5 / m * 1e3, bu}'
  done
done
for ranks in ${RANKS:-1 2}; do
  paste "$T/rate_new_$ranks" "$T/rate_old_$ranks" | awk '{print $1/$2}' > "$T/ratio_$ranks"
  echo "new / old, $ranks rank(s): median $(median < "$T/ratio_$ranks") (range $(range < "$T/ratio_$ranks"))"
done
if [ -s "$T/rate_new_1" ] && [ -s "$T/rate_new_2" ]; then
  m1=$(median < "$T/rate_new_1")
  m2=$(median < "$T/rate_new_2")
  awk -v a="$m2" -v b="$m1" 'BEGIN{printf "new build, 2 ranks against 1: efficiency %.0f%%\n", 50 * a / b}'
fi
