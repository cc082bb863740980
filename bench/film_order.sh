#!/usr/bin/env bash
# What the primaries' order costs the engine: one dem-run on a film in its own order (deposition:
# aggregate by aggregate) and on the same film reordered by bench/film_order.py, alternately
# ROUNDS times per effect set and thread count; prints the median particle-steps/s of each and the
# median ratio (reordered / film order) with its range.
# Usage: bench/film_order.sh DEM_RUN FILM.h5 [STEPS] [ROUNDS] [ORDER]
# Environment: SETS, THREADS as in bench/paired.sh. ORDER: morton (default) or random.
set -euo pipefail
BIN=$1 FILM=$2
STEPS=${3:-1000}
ROUNDS=${4:-3}
ORDER=${5:-morton}
SETS=${SETS:-hertz,damping,sliding,rolling hertz,damping,sliding,rolling,bridges,walls capillary,solvation,hertz,damping,sliding,rolling,bridges,walls}
THREADS=${THREADS:-1 2}
PY=$([ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)
export OMP_WAIT_POLICY=passive
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$PY" "$(dirname "$0")/film_order.py" "$FILM" "$T/reordered.h5" --order "$ORDER"
rate() { OMP_NUM_THREADS=$1 "$BIN" run "$2" --steps "$STEPS" --observe-every "$STEPS" --effects "$3" -o "$T/o.h5" 2>&1 |
  grep -o '([0-9.e+]* particle-steps/s)' | tr -d '(' | awk '{print $1}'; }
med() { sort -g | awk '{a[NR]=$1} END{m=(NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2; printf "%.3g", m}'; }
echo "film: $FILM, $STEPS steps per run, $ROUNDS rounds, $ORDER order against film order; $(nproc) cores, $(date -u +%F)"
echo
echo "| effects | threads | film order | $ORDER order | $ORDER / film (median, range) |"
echo "|---|---|---|---|---|"
for set in $SETS; do
  for th in $THREADS; do
    : > "$T/a"; : > "$T/b"; : > "$T/r"
    for r in $(seq "$ROUNDS"); do
      a=$(rate "$th" "$FILM" "$set"); b=$(rate "$th" "$T/reordered.h5" "$set")
      echo "$a" >> "$T/a"; echo "$b" >> "$T/b"
      awk -v a="$a" -v b="$b" 'BEGIN{printf "%.4f\n", b / a}' >> "$T/r"
    done
    range=$(sort -g "$T/r" | awk 'NR==1{lo=$1} {hi=$1} END{printf "%.2f-%.2f", lo, hi}')
    echo "| $set | $th | $(med < "$T/a") | $(med < "$T/b") | $(med < "$T/r") ($range) |"
  done
done
