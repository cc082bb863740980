#!/usr/bin/env bash
# What the primaries' order costs the engine: one dem-run on a film in its own order (deposition:
# aggregate by aggregate) as "before" and on the same film reordered by bench/film_order.py as
# "after", by bench/paired.sh (rounds alternate, medians and ranges of the ratios).
# Usage: bench/film_order.sh DEM_RUN FILM.h5 [STEPS] [ROUNDS] [ORDER]
# Environment: SETS, THREADS as in bench/paired.sh. ORDER: morton (default), aggregates, height or
# random.
set -euo pipefail
BIN=$1 FILM=$2
STEPS=${3:-1000}
ROUNDS=${4:-3}
ORDER=${5:-morton}
PY=$([ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$PY" "$(dirname "$0")/film_order.py" "$FILM" "$T/$ORDER.h5" --order "$ORDER"
NEW_FILM=$T/$ORDER.h5 "$(dirname "$0")/paired.sh" "$BIN" "$BIN" "$FILM" "$STEPS" "$ROUNDS"
