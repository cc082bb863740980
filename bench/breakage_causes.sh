#!/usr/bin/env bash
# What moves the broken-bridge fraction and the median aggregate at 4.2 GPa: the demo's chain
# (workflows/demo: 2,344 primaries on 250 x 250 nm, elastic bridges of 4.2 GPa, wall 10 m/s) with
# its scene changed one key at a time: the bridge-creation distance factor (bridges.f_create,
# default 1.1), the bridge radius factor (bridges.lambda, default 0.48) and the authors' code's
# conventions (authors.conventions = all). Three seeds each; prints a Markdown table of what
# fragments reports after release from 0.4 and 3.4 MPa (mean ± standard deviation over the seeds)
# and the time of one chain. WORK may be bench/psd_cutoff.sh's folder: its films are the default.
#   bench/breakage_causes.sh build WORK [SEEDS]      # about an hour on 2 cores
. "$(dirname "$0")/study_setup.sh"
SCENE="$ROOT/workflows/demo/scene.ini"
# KEY-VALUE (no "=" in a folder name: make would read the target as a variable).
VARIANTS="default f_create-1.05 f_create-1.2 lambda-0.40 lambda-0.56 conventions-all"
mkdir -p "$T/scenes"
for v in $VARIANTS; do
  s="$T/scenes/$v.ini"
  cp "$SCENE" "$s"
  case $v in
    f_create-* | lambda-*) sed -i "/^\[bridges\]/a ${v%%-*} = ${v#*-}" "$s" ;;
    conventions-*) printf '\n[authors]\nconventions = %s\n' "${v#*-}" >> "$s" ;;
  esac
done
for v in $VARIANTS; do
  for s in $SEEDS; do
    # The default is the demo's own scene file (so that films already made there are reused).
    if [ "$v" = default ]; then W="$T/seed$s" scene=(); else W="$T/$v/seed$s" scene=(SCENE="$T/scenes/$v.ini"); fi
    [ -f "$W/release-3.4_fragments.json" ] && [ -f "$W/release-0.4_fragments.json" ] && continue
    start=$(date +%s)
    make -s -C "$ROOT/workflows/demo" BIN="$B" OUT="$W" SEED="$s" "${scene[@]}" -j2 \
      "$W/release-0.4_fragments.json" "$W/release-3.4_fragments.json" >&2
    echo $(( $(date +%s) - start )) > "$W/chain.seconds"
  done
done
"$PY" - "$T" "$SEEDS" "$VARIANTS" <<'EOF'
import json, os, statistics, sys
work, seeds, variants = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()

def ms(v, fmt="{:.2f}"):
    return (fmt + " ± " + fmt).format(statistics.mean(v), statistics.stdev(v)) if len(v) > 1 else fmt.format(v[0])

print(f"Films: the demo's (4.2 GPa, wall 10 m/s), seeds {', '.join(seeds)}; one scene key changed "
      "per row; mean ± standard deviation over the seeds.\n")
print("| scene | broken 0.4 MPa (%) | broken 3.4 MPa (%) | of them normal (3.4 MPa, %) | median aggregate initially / 0.4 / 3.4 MPa | single primaries 3.4 MPa (% of aggregates) | bridges initially | s per chain |")
print("|---|---|---|---|---|---|---|---|")
for v in variants:
    dirs = [f"{work}/seed{s}" if v == "default" else f"{work}/{v}/seed{s}" for s in seeds]
    if not all(os.path.exists(f"{d}/release-3.4_fragments.json") for d in dirs):
        print(f"| {v} | not run yet | | | | | | |")
        continue
    lo = [json.load(open(f"{d}/release-0.4_fragments.json")) for d in dirs]
    hi = [json.load(open(f"{d}/release-3.4_fragments.json")) for d in dirs]
    broken = lambda r: 100 * (r["broken_fraction_normal"] + r["broken_fraction_tangential"])  # noqa: E731
    normal = [100 * r["broken_fraction_normal"] / max(1e-12, r["broken_fraction_normal"] + r["broken_fraction_tangential"]) for r in hi]
    secs = [float(open(f"{d}/chain.seconds").read()) for d in dirs if os.path.exists(f"{d}/chain.seconds")]
    print(f"| {v} | {ms([broken(r) for r in lo])} | {ms([broken(r) for r in hi])} | {ms(normal, '{:.0f}')} | "
          f"{ms([r['median_size_initial'] for r in hi], '{:.1f}')} / {ms([r['median_size'] for r in lo], '{:.1f}')} / "
          f"{ms([r['median_size'] for r in hi], '{:.1f}')} | {ms([100 * r['single_fraction'] for r in hi], '{:.1f}')} | "
          f"{ms([r['bridges_initial'] for r in hi], '{:.0f}')} | {statistics.median(secs) if secs else float('nan'):.0f} |")
EOF
