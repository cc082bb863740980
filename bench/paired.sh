#!/usr/bin/env bash
# Before/after of an engine change: two dem-run binaries on the same film, run alternately ROUNDS
# times per effect set and thread count (which goes first alternates too); prints each one's median particle-steps/s (the stage's
# own rate, setup excluded), the median of the per-round ratios NEW / OLD with their range, and the
# ratio of the two binaries' best rounds (other load on the machine only ever slows a run down, so
# the best round is the one nearest the binary's own speed).
# Usage: bench/paired.sh OLD_DEM_RUN NEW_DEM_RUN FILM.h5 [STEPS] [ROUNDS]
# Environment: SETS (effect sets separated by spaces; default contacts-only, bonded, full),
# THREADS (default "1 2"), NEW_FILM (the film NEW runs on, default FILM: one binary on two orders
# of a film is bench/film_order.sh), DT (the time step, default the film's scene's; 5e-15 s holds
# the benchmark films together as a compaction does, see bench/peers.sh).
set -euo pipefail
OLD=$1 NEW=$2 FILM=$3
NEW_FILM=${NEW_FILM:-$FILM}
STEPS=${4:-1000}
ROUNDS=${5:-5}
SETS=${SETS:-hertz,damping,sliding,rolling hertz,damping,sliding,rolling,bridges,walls capillary,solvation,hertz,damping,sliding,rolling,bridges,walls}
THREADS=${THREADS:-1 2}
DT_ARG=()
[ -z "${DT:-}" ] || DT_ARG=(--dt "$DT")
export OMP_WAIT_POLICY=passive
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
rate() { OMP_NUM_THREADS=$2 "$1" run "$4" --steps "$STEPS" --observe-every "$STEPS" --effects "$3" "${DT_ARG[@]}" -o "$T/o.h5" 2>&1 |
  grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{print $1}'; }
med() { sort -g | awk '{a[NR]=$1} END{m=(NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2; printf "%.3g", m}'; }
echo "film: $FILM$([ "$NEW_FILM" = "$FILM" ] || echo " (after: $NEW_FILM)"), $STEPS steps per run${DT:+ at dt $DT s}, $ROUNDS rounds; $(nproc) cores, $(date -u +%F)"
echo
echo "| effects | threads | before | after | after / before (median, range) | best after / best before |"
echo "|---|---|---|---|---|---|"
for set in $SETS; do
  for th in $THREADS; do
    : > "$T/old"; : > "$T/new"; : > "$T/ratio"
    for r in $(seq "$ROUNDS"); do
      # The order alternates between rounds: the second of two runs in a row was measured up to
      # 2% slower or faster than the first on this machine (the same binary twice).
      if [ $((r % 2)) = 1 ]; then
        a=$(rate "$OLD" "$th" "$set" "$FILM"); b=$(rate "$NEW" "$th" "$set" "$NEW_FILM")
      else
        b=$(rate "$NEW" "$th" "$set" "$NEW_FILM"); a=$(rate "$OLD" "$th" "$set" "$FILM")
      fi
      echo "$a" >> "$T/old"; echo "$b" >> "$T/new"
      awk -v a="$a" -v b="$b" 'BEGIN{printf "%.4f\n", b / a}' >> "$T/ratio"
    done
    range=$(sort -g "$T/ratio" | awk 'NR==1{lo=$1} {hi=$1} END{printf "%.2f-%.2f", lo, hi}')
    best=$(awk -v a="$(sort -g "$T/old" | tail -1)" -v b="$(sort -g "$T/new" | tail -1)" 'BEGIN{printf "%.3f", b / a}')
    echo "| $set | $th | $(med < "$T/old") | $(med < "$T/new") | $(med < "$T/ratio") ($range) | $best |"
  done
done
