#!/usr/bin/env bash
# Whether a change that moves the bits of a result (a new order of the primaries, a new sum order,
# single precision) leaves the released films where they were, statistically: the film-size
# protocol (deposit, equilibrate, one descent through 0.4 and 3.4 MPa, both releases, porosity,
# pore sizes and fragments) run by both builds on the same seeds, and every quantity of the paper
# report compared (workflows/wall-speed/summary.py --check-spread): each mean within twice the
# seeds' spread of the other build's. Prints the tables; exit 1 if a quantity moved further.
# Usage: bench/statcheck.sh OLD_BUILD NEW_BUILD [OUT]   (build folders with dem-run, deposit, ...)
# Environment: SEEDS (default "1 2 3"), DENSITY (primaries per um^2, 37500), WIDTH (box, nm, 250),
# MODELS ("15 4.2": elastic bridges of 15 and 4.2 GPa; "single" too), WALL_SPEED (5), JOBS (2).
# The runs resume (make): an interrupted check picks up where it stopped. About 85 minutes of
# both cores here for the defaults (12 chains of about 14 minutes on one thread, two at a time).
set -euo pipefail
HERE=$(cd "$(dirname "$0")/.." && pwd)
OLD=$(cd "$1" && pwd) NEW=$(cd "$2" && pwd)
OUT=$(mkdir -p "${3:-statcheck}" && cd "${3:-statcheck}" && pwd)
SEEDS=${SEEDS:-1 2 3}
DENSITY=${DENSITY:-37500}
WIDTH=${WIDTH:-250}
MODELS=${MODELS:-15 4.2}
WALL_SPEED=${WALL_SPEED:-5}
JOBS=${JOBS:-2}
PYTHON=$(command -v /usr/bin/python3 || command -v python3)
for side in before after; do
  bin=$OLD
  [ $side = after ] && bin=$NEW
  for tool in dem-run deposit porosity psd fragments; do
    [ -x "$bin/$tool" ] || { echo "statcheck: $bin/$tool: not found (a build folder?)" >&2; exit 2; }
  done
  make -s -C "$HERE/workflows/film-size" results BIN="$bin" OUT="$OUT/$side" \
    WALL_SPEED="$WALL_SPEED" SEEDS="$SEEDS" DENSITIES="$DENSITY" WIDTHS="$WIDTH" \
    MODELS="$MODELS" PSD_MODELS="$MODELS" PRESSURES="0.4 3.4" -j"$JOBS" >&2
done
echo "statcheck: before $OLD, after $NEW; $(date -u +%F)" >&2
"$PYTHON" "$HERE/workflows/wall-speed/summary.py" "$OUT" --speeds "before after" --seeds "$SEEDS" \
  --models "$MODELS" --film "${DENSITY}_${WIDTH}" --pressures "0.4 3.4" --axis build \
  --title "Released films of two builds (wall $WALL_SPEED m/s)" --check-spread
