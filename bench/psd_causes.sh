#!/usr/bin/env bash
# What moves the median pore on films that are already made: psd on the demo's films of
# bench/psd_cutoff.sh (three seeds; WORK is that script's folder) for the deposited film, the
# released films at 0.4 and 3.4 MPa in the bulk (psd's default), the same with the analysis spheres
# at the contact radius (nominal + 0.075 nm, the DEM's contact diameter d + 0.15 nm), and the whole
# film instead of the bulk. Prints a Markdown table of d50 (Q2 and volume-weighted), mean ±
# standard deviation over the seeds, nm.
#   bench/psd_causes.sh build WORK [SEEDS]
. "$(dirname "$0")/study_setup.sh"
psd() {  # psd FILM OUT.json [options]: skipped when OUT.json exists
  local film=$1 out=$2
  shift 2
  [ -f "$out" ] || { "$B/psd" "$film" --json -q "$@" > "$out.tmp" && mv "$out.tmp" "$out"; }
}
for s in $SEEDS; do
  W="$T/seed$s"
  for p in 0.4 3.4; do
    [ -f "$W/release-$p.h5" ] || make -s -C "$ROOT/workflows/demo" BIN="$B" OUT="$W" SEED="$s" -j2 \
      "$W/release-$p.h5" >&2
  done
  [ -f "$W/film.h5" ] || make -s -C "$ROOT/workflows/demo" BIN="$B" OUT="$W" SEED="$s" "$W/film.h5" >&2
  # The deposited film: its bulk where it has one, else the whole film (said in the row).
  psd "$W/film.h5" "$W/cause-deposited.json" --seed "$s" --region bulk 2>/dev/null ||
    psd "$W/film.h5" "$W/cause-deposited.json" --seed "$s" --region all
  for p in 0.4 3.4; do
    psd "$W/release-$p.h5" "$W/cause-bulk-$p.json" --seed "$s"
    psd "$W/release-$p.h5" "$W/cause-whole-$p.json" --seed "$s" --region all
    c="$W/release-$p-contact.h5"
    [ -f "$c" ] || "$PY" - "$W/release-$p.h5" "$c" <<'EOF'
import shutil, sys
import h5py
shutil.copy(sys.argv[1], sys.argv[2] + ".tmp")
with h5py.File(sys.argv[2] + ".tmp", "a") as f:
    f["particles/all/radius"][...] = f["particles/all/radius"][()] + 0.075e-9
import os
os.rename(sys.argv[2] + ".tmp", sys.argv[2])
EOF
    psd "$c" "$W/cause-contact-$p.json" --seed "$s"
  done
done
"$PY" - "$T" "$SEEDS" <<'EOF'
import json, statistics, sys
work, seeds = sys.argv[1], sys.argv[2].split()

def ms(v):
    v = [x * 1e9 for x in v]
    return f"{statistics.mean(v):.1f} ± {statistics.stdev(v):.1f}" if len(v) > 1 else f"{v[0]:.1f}"

def row(label, name):
    r = [json.load(open(f"{work}/seed{s}/{name}.json")) for s in seeds]
    regions = sorted({x.get("region", "?") for x in r})
    print(f"| {label} | {'/'.join(regions)} | {ms([x['d50'] for x in r])} | "
          f"{ms([x['d50_volume'] for x in r])} | {ms([x['d2.5'] for x in r])} - {ms([x['d97.5'] for x in r])} |")

print(f"Films: the demo's (workflows/demo: 2,344 primaries on 250 x 250 nm, wall 10 m/s), seeds "
      f"{', '.join(seeds)}; psd defaults (tolerance 1e-3, --d-min 1 nm); mean ± standard deviation "
      "over the seeds, nm.\n")
print("| film and analysis | region | d50 Q2 | d50 volume | Q2 d2.5 - d97.5 |")
print("|---|---|---|---|---|")
row("deposited", "cause-deposited")
for p in ("0.4", "3.4"):
    row(f"released from {p} MPa, nominal radii (default)", f"cause-bulk-{p}")
    row(f"released from {p} MPa, contact radii (+0.075 nm)", f"cause-contact-{p}")
    row(f"released from {p} MPa, whole film", f"cause-whole-{p}")
EOF
