#!/usr/bin/env bash
# The effect of each of the authors' code's conventions on their scene: the compression of
# examples/authors-31 (dry and wet) with all conventions, with all but one, and with none (our
# physics). Prints a Markdown table: peak force on the top wall (step) and the broken bridges.
#   examples/authors-31/conventions_table.sh BUILD_DIR [OUT_DIR]
set -euo pipefail
BIN=$(cd "${1:?usage: conventions_table.sh BUILD_DIR [OUT_DIR]}" && pwd)
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=${2:-$(mktemp -d)}
mkdir -p "$OUT"
cd "$HERE"
PY=$(command -v /usr/bin/python3 || command -v python3)
DRY=hertz,damping,sliding,rolling,bridges,walls
WET=capillary,solvation,$DRY
NAMES=$("$BIN/dem-run" --list-effects | sed -n '/conventions/,$p' | tail -n +2 | cut -f1)
"$BIN/convert" aggregate31.csv --columns id,aggregate,x,y,z,d,skip,skip --radius-shift -0.075e-9 \
  -q -o "$OUT/start.h5"
compress() {  # name effects conventions
  "$BIN/dem-run" run "$OUT/start.h5" --config scene.ini --effects "$2" --authors.conventions "$3" \
    --steps 1000 -q -o "$OUT/$1_rest.h5"
  "$BIN/dem-run" run "$OUT/$1_rest.h5" --config scene.ini --effects "$2" --authors.conventions "$3" \
    --walls.lower 0 --walls.upper 0 --walls.upper_velocity -0.5 --steps 180000 --observe-every 500 \
    -q -o "$OUT/$1.h5"
}
summary() {  # name -> "peak nN (step) | broken bridges"
  "$PY" - "$OUT/$1.h5" <<'PYEOF'
import sys, h5py, numpy as np
with h5py.File(sys.argv[1]) as f:
    force, step = f["observables/force_upper/value"][()], f["observables/force_upper/step"][()]
    pairs = f["connectivity/sinter_bridges"][()]
    st = f["connectivity/sinter_bridge_state"]
    status, t = st["status"][()], st["break_time"][()]
k = int(np.argmax(force))
broken = ", ".join(f"{pairs[b][0] + 1}-{pairs[b][1] + 1} {'normal' if status[b] == 1 else 'tangential'} "
                   f"at {round(t[b] / 5e-13)}" for b in np.nonzero(status)[0]) or "none"
print(f"{force[k] * 1e9:.2f} ({step[k]}) | {broken}", end="")
PYEOF
}
echo "| conventions | dry: peak nN (step) | dry: broken | wet: peak nN (step) | wet: broken |"
echo "|---|---|---|---|---|"
row() {  # label conventions
  compress "dry_$1" "$DRY" "$2" & compress "wet_$1" "$WET" "$2"; wait
  echo "| $3 | $(summary "dry_$1") | $(summary "wet_$1") |"
}
row all all "all"
for n in $NAMES; do row "no_$n" "$(echo "$NAMES" | grep -vx "$n" | paste -sd,)" "all but $n"; done
row none none "none (our physics)"
