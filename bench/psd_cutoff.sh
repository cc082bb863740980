#!/usr/bin/env bash
# The psd cut-off --d-min against what psd reports: d50 and the 2.5-97.5% range of Q2 and of the
# volume-weighted distribution, on the demo's released films (2,344 primaries on 250 x 250 nm, bulk
# region) at 0.4 and 3.4 MPa, three seeds (mean ± standard deviation over the seeds), with the
# time of one psd run. Prints a Markdown table.
#   bench/psd_cutoff.sh build [SEEDS] [WORK]      # about 15 minutes on 2 cores, most of it the films
set -euo pipefail
B=$(cd "${1:-build}" && pwd)
SEEDS=${2:-1 2 3}
T=${3:-$(mktemp -d)}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
# Debian's python3 (h5py, numpy), not one earlier on PATH without them.
PY=$([ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)
CUTOFFS="0 0.5 1 2 5"
mkdir -p "$T"
for s in $SEEDS; do
  make -s -C "$ROOT/workflows/demo" BIN="$B" OUT="$T/seed$s" SEED="$s" -j2 \
    "$T/seed$s/release-0.4.h5" "$T/seed$s/release-3.4.h5" >&2
  for p in 0.4 3.4; do
    for d in $CUTOFFS; do
      j="$T/seed$s/psd-$p-$d.json"
      [ -f "$j" ] && continue
      start=$(date +%s.%N)
      "$B/psd" "$T/seed$s/release-$p.h5" --d-min "${d}e-9" --seed "$s" --json -q > "$j.tmp"
      end=$(date +%s.%N)
      "$PY" -c "import json,sys; r=json.load(open(sys.argv[1])); r['seconds']=float(sys.argv[2]); json.dump(r,open(sys.argv[1],'w'))" \
        "$j.tmp" "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')"
      mv "$j.tmp" "$j"
    done
  done
done
"$PY" - "$T" "$SEEDS" "$CUTOFFS" <<'EOF'
import json, statistics, sys
work, seeds, cutoffs = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()

def ms(values, scale=1e9):
    v = [x * scale for x in values]
    return f"{statistics.mean(v):.1f} ± {statistics.stdev(v):.1f}" if len(v) > 1 else f"{v[0]:.1f}"

print(f"Films: the demo's released films (workflows/demo), seeds {', '.join(seeds)}; psd with its "
      "default tolerance (1e-3); mean ± standard deviation over the seeds, nm.\n")
print("| pressure | --d-min (nm) | d50 Q2 | Q2 d2.5 - d97.5 | d50 volume | volume d2.5 - d97.5 | pore points | s per psd run |")
print("|---|---|---|---|---|---|---|---|")
for p in ("0.4", "3.4"):
    for d in cutoffs:
        r = [json.load(open(f"{work}/seed{s}/psd-{p}-{d}.json")) for s in seeds]
        col = lambda k: [x[k] for x in r]  # noqa: E731
        print(f"| {p} MPa | {d} | {ms(col('d50'))} | {ms(col('d2.5'))} - {ms(col('d97.5'))} | "
              f"{ms(col('d50_volume'))} | {ms(col('d2.5_volume'))} - {ms(col('d97.5_volume'))} | "
              f"{statistics.median(col('samples')):.0f} | {statistics.median(col('seconds')):.1f} |")
EOF
