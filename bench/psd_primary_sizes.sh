#!/usr/bin/env bash
# The primary size distribution against the median pore: what the paper's "median diameter of 9.0 nm
# and a geometrical standard deviation of 1.45" leaves open, on the film-size protocol
# (workflows/film-size: 37,500 primaries per um^2 in a 250 nm box, elastic bridges of 15 GPa, wall
# 5 m/s; three seeds): whether 9.0 nm is the number median (ours) or the mass median (a number
# median of 9.0 exp(-3 ln^2 1.45) = 5.95 nm, within the same 5-20 nm truncation). A wider
# truncation (2-40 nm) is not run: at the scene's time step of 5e-13 s its 2 nm primaries make the
# equilibration unstable (dem-run stops with a non-finite position), and a smaller step is another
# study.
# Prints a Markdown table of the bulk porosity and both median pores after release (mean ±
# standard deviation over the seeds) and the time of one chain.
#   bench/psd_primary_sizes.sh build WORK [SEEDS]      # about 15 minutes on 2 cores
. "$(dirname "$0")/study_setup.sh"
declare -A ARGS=([default]="" [mass-median-9nm]="--dp-median 5.95")
NAMES="default mass-median-9nm"
for name in $NAMES; do
  targets=()
  for s in $SEEDS; do
    for p in 0.4 3.4; do targets+=("$T/$name/release_37500_250_${s}_15_${p}.h5"); done
  done
  make -s -C "$ROOT/workflows/film-size" BIN="$B" OUT="$T/$name" DENSITIES=37500 WIDTHS=250 \
    SEEDS="$SEEDS" DEPOSIT_ARGS="${ARGS[$name]}" -j2 "${targets[@]}" >&2
  # The analyses as the film-size workflow runs them (psd falls back to the whole film without
  # a bulk; a porosity without a bulk is recorded as refused).
  for r in "${targets[@]}"; do
    base=${r%.h5}
    [ -f "${base}_psd.h5" ] || "$B/psd" "$r" --region bulk --tolerance 0.01 --min-points 2000 -q \
      -o "${base}_psd.h5" > /dev/null 2>&1 ||
      "$B/psd" "$r" --region all --tolerance 0.01 --min-points 2000 -q -o "${base}_psd.h5" > /dev/null
    [ -f "${base}_bulk.json" ] || { "$B/porosity" "$r" --region bulk --target-error 1e-3 --json -q \
      > "${base}_bulk.json.tmp" 2> /dev/null && mv "${base}_bulk.json.tmp" "${base}_bulk.json"; } ||
      { echo '{"refused": true}' > "${base}_bulk.json"; rm -f "${base}_bulk.json.tmp"; }
  done
done
"$PY" - "$T" "$SEEDS" "$NAMES" <<'EOF'
import json, os, statistics, sys
import h5py
work, seeds, names = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
ARGS_TEXT = {"default": "(number median 9.0 nm, 5-20 nm)", "mass-median-9nm": "(--dp-median 5.95)"}

def ms(v, fmt):
    return (fmt + " ± " + fmt).format(statistics.mean(v), statistics.stdev(v)) if len(v) > 1 else fmt.format(v[0])

def chain_seconds(folder, s):
    total = 0.0
    for f in os.listdir(folder):
        if f.endswith(".time") and f"_37500_250_{s}" in f and ("_15" in f or f.startswith("film_")):
            marks = open(os.path.join(folder, f)).read().split()
            starts = [float(x) for k, x in zip(marks[::2], marks[1::2]) if k == "start"]
            ends = [float(x) for k, x in zip(marks[::2], marks[1::2]) if k == "end"]
            total += sum(e - b for b, e in zip(starts, ends))
    return total

print(f"Films: the film-size protocol at 37,500 primaries per um^2, 250 nm box, 15 GPa, seeds "
      f"{', '.join(seeds)}; psd as that workflow runs it (tolerance 0.01, bulk region); mean ± "
      "standard deviation over the seeds.\n")
print("| primary sizes | bulk porosity 0.4 / 3.4 MPa | d50 Q2 0.4 / 3.4 MPa (nm) | d50 volume 0.4 / 3.4 MPa (nm) | min per chain |")
print("|---|---|---|---|---|")
for name in names:
    cells = []
    for key in ("porosity", "d50", "d50_volume"):
        per_p = []
        for p in ("0.4", "3.4"):
            v = []
            for s in seeds:
                base = f"{work}/{name}/release_37500_250_{s}_15_{p}"
                if key == "porosity":
                    b = json.load(open(base + "_bulk.json"))
                    if not b.get("refused"):
                        v.append(b["porosity"])
                else:
                    with h5py.File(base + "_psd.h5", "r") as f:
                        v.append(f["results"][key][()] * 1e9)
            per_p.append(ms(v, "{:.3f}" if key == "porosity" else "{:.1f}") if v else "no bulk")
        cells.append(" / ".join(per_p))
    minutes = statistics.median([chain_seconds(f"{work}/{name}", s) / 60 for s in seeds])
    print(f"| {name} {ARGS_TEXT.get(name, '')} | {cells[0]} | {cells[1]} | {cells[2]} | {minutes:.1f} |")
EOF
