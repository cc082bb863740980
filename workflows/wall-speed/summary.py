"""Summary of workflows/wall-speed: each quantity of the paper report against the wall speed, mean
and sample standard deviation over the seeds, its difference to the slowest speed with that
difference's standard error, and the time of a chain.

    python3 summary.py OUT --speeds "0.5 1 2 5 10" --seeds "1 2 3" --models "15 4.2 single" \
        --film 37500_250 --pressures "0.4 3.4"

The same tables compare any folders of film-size results laid out as OUT/SPEED: bench/statcheck.sh
passes two builds' results as "before" and "after" (--axis, --title) and asks with --check-spread
whether each quantity's mean moved by more than twice the seeds' spread (exit 1 if one did).
With --json FILE the same numbers go to FILE as well (workflows/paper reads them to state the
measured wall-speed correction beside the rows of its report).
"""
import argparse
import glob
import json
import math
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "film-size"))
from stage_times import segments  # noqa: E402 (the film-size workflow's reader of TARGET.time)

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--speeds", required=True)
ap.add_argument("--seeds", required=True)
ap.add_argument("--models", required=True)
ap.add_argument("--film", required=True)
ap.add_argument("--pressures", required=True)
ap.add_argument("--axis", default="wall (m/s)", help="the first column's heading")
ap.add_argument("--title", default="Wall speed on films with a bulk")
ap.add_argument("--check-spread", action="store_true",
                help="a verdict per quantity: |Δ| within twice the larger of the two sides' sample "
                     "standard deviations over the seeds; exit 1 if any is beyond")
ap.add_argument("--json", help="also write the means, spreads and differences to this file")
ap.add_argument("--source", default="", help="a line for the JSON on what made these films")
a = ap.parse_args()
OUT, SPEEDS, SEEDS = a.out, a.speeds.split(), a.seeds.split()
MODELS, PRESSURES, FILM = a.models.split(), a.pressures.split(), a.film
LABEL = {"15": "elastic 15 GPa", "4.2": "elastic 4.2 GPa", "single": "single primaries"}


def base(speed, seed, model, p):
    return os.path.join(OUT, speed, f"release_{FILM}_{seed}_{model}_{p}")


def porosity(region):
    def get(b):
        with open(f"{b}_{region}.json") as f:
            j = json.load(f)
        return math.nan if j.get("refused") else j["porosity"]
    return get


def psd(key):
    def get(b):
        with h5py.File(f"{b}_psd.h5", "r") as f:
            r = f["results"]
            return r[key][()] * 1e9 if key in r else math.nan
    return get


def fragments(key, scale=1.0):
    def get(b):
        with h5py.File(f"{b}_fragments.h5", "r") as f:
            return f["results"][key][()] * scale
    return get


# (heading, reader, format, the model it does not apply to, key in the JSON output)
QUANTITIES = [
    ("porosity, whole film", porosity("all"), "{:.4f}", None, "porosity_all"),
    ("porosity, bulk", porosity("bulk"), "{:.4f}", None, "porosity_bulk"),
    ("d50 of Q2 (nm)", psd("d50"), "{:.1f}", None, "d50_nm"),
    ("d50 of volume (nm)", psd("d50_volume"), "{:.1f}", None, "d50_volume_nm"),
    ("bridges broken in tension (%)", fragments("broken_fraction_normal", 100), "{:.2f}", "single",
     "broken_normal_percent"),
    ("bridges broken in shear (%)", fragments("broken_fraction_tangential", 100), "{:.2f}", "single",
     "broken_tangential_percent"),
    ("median aggregate (primaries)", fragments("median_size"), "{:.1f}", "single", "median_size"),
    ("single primaries (%)", fragments("single_fraction", 100), "{:.2f}", "single",
     "single_percent"),
]


def values(get, speed, model, p):
    """The seeds' values that exist and are finite, and how many exist (a film without a bulk
    region has its porosity file, marked refused: it exists without a value)."""
    v = []
    for s in SEEDS:
        try:
            v.append(float(get(base(speed, s, model, p))))
        except (OSError, KeyError):
            pass
    v = np.array(v)
    return v[np.isfinite(v)], len(v)


def read_pauses():
    """Intervals (start, end in s since the epoch) in OUT/pauses during which the runs were
    stopped (SIGSTOP, e.g. to measure something else on a quiet machine): not chain time."""
    path = os.path.join(OUT, "pauses")
    if not os.path.exists(path):
        return []
    return [tuple(map(float, line.split()[:2])) for line in open(path) if line.strip()]


PAUSES = read_pauses()


def paused_within(start, end):
    return sum(max(0.0, min(end, b) - max(start, a)) for a, b in PAUSES)


def chain_minutes(speed, seed, model):
    """Wall-clock minutes of one chain (deposit, equilibrate, descent, releases), from the stages'
    recorded times; None until the chain has ended with every stage's time recorded."""
    tag = f"{FILM}_{seed}"
    if not os.path.exists(base(speed, seed, model, PRESSURES[-1]) + "_all.json"):
        return None
    total = 0.0
    for path in [os.path.join(OUT, speed, f"film_{tag}.h5.time")] + \
            glob.glob(os.path.join(OUT, speed, f"*_{tag}_{model}*.time")):
        pairs = segments(path)
        if pairs is None:
            return None
        total += sum(end - start - paused_within(start, end) for start, end in pairs)
    return total / 60


def cell(v, present, fmt):
    if not len(v):
        return f"no bulk ({present})" if present else "not run yet"
    return fmt.format(v.mean()) + (" ± " + fmt.format(v.std(ddof=1)) if len(v) > 1 else "") + \
        f" ({len(v)})"


print(f"# {a.title}\n")
print(f"Films: {FILM.replace('_', ' primaries per um^2, box ')} nm, seeds {', '.join(SEEDS)}; the "
      "film-size protocol (release 30 nm, steady 10 ns). Each cell: mean ± sample standard "
      f"deviation over the seeds (their number). Δ: the mean's difference to the first row "
      f"({SPEEDS[0]}), "
      "with its standard error sqrt(s1^2/n1 + s2^2/n2); **beyond** marks |Δ| > 2 standard "
      "errors." + (" **outside spread** marks |Δ| > 2 max(s1, s2), twice the larger of the two "
                   "sides' spreads over the seeds (a film's own variability)." if a.check_spread
                   else "") + "\n")
ref = SPEEDS[0]
outside = []
# JSON: per speed, model, pressure and quantity key: mean, sd, n and, against the first row,
# delta (this speed's mean minus the reference's) and its standard error se.
record = {"reference": ref, "film": FILM, "seeds": SEEDS, "source": a.source, "speeds": {}}
for model in MODELS:
    for p in PRESSURES:
        rows = [(n, g, f, key) for n, g, f, skip, key in QUANTITIES if skip != model]
        print(f"\n**{LABEL.get(model, model)}, released from {p} MPa**\n")
        print(f"| {a.axis} | " + " | ".join(n for n, _, _, _ in rows) + " |")
        print("|---" * (len(rows) + 1) + "|")
        for speed in SPEEDS:
            cells = []
            for name, get, fmt, key in rows:
                v, present = values(get, speed, model, p)
                text = cell(v, present, fmt)
                r, _ = values(get, ref, model, p)
                entry = {"n": len(v)}
                if len(v):
                    entry["mean"] = float(v.mean())
                if len(v) > 1:
                    entry["sd"] = float(v.std(ddof=1))
                record["speeds"].setdefault(speed, {}).setdefault(model, {}).setdefault(
                    p, {})[key] = entry
                if speed != ref and len(v) > 1 and len(r) > 1:
                    d = v.mean() - r.mean()
                    se = math.sqrt(v.var(ddof=1) / len(v) + r.var(ddof=1) / len(r))
                    entry.update(delta=float(d), se=float(se))
                    text += f"; Δ {fmt.format(d)} ± {fmt.format(se)}"
                    if abs(d) > 2 * se:
                        text += " **beyond**"
                    spread = max(v.std(ddof=1), r.std(ddof=1))
                    if a.check_spread and abs(d) > 2 * spread:
                        text += " **outside spread**"
                        outside.append(f"{LABEL.get(model, model)}, {p} MPa, {name}: {speed} "
                                       f"{fmt.format(v.mean())} against {fmt.format(r.mean())} "
                                       f"(spread {fmt.format(spread)})")
                cells.append(text)
            print(f"| {speed} | " + " | ".join(cells) + " |")
print("\n**Time of one chain (deposit, equilibrate, one descent through both pressures, both "
      "releases; one thread, beside one other chain), median over the finished seeds (minutes)**\n")
print(f"| {a.axis} | " + " | ".join(LABEL.get(m, m) for m in MODELS) + " |")
print("|---" * (len(MODELS) + 1) + "|")
for speed in SPEEDS:
    cells = []
    for model in MODELS:
        t = [x for x in (chain_minutes(speed, s, model) for s in SEEDS) if x is not None]
        cells.append(f"{np.median(t):.1f} ({len(t)})" if t else "not run yet")
        if t:
            record["speeds"].setdefault(speed, {}).setdefault(model, {})["chain_minutes"] = \
                float(np.median(t))
    print(f"| {speed} | " + " | ".join(cells) + " |")
if a.json:
    with open(a.json + ".tmp", "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(a.json + ".tmp", a.json)
if a.check_spread:
    print()
    if outside:
        print(f"**{len(outside)} quantities moved by more than twice the seeds' spread:**\n")
        for line in outside:
            print(f"- {line}")
        sys.exit(1)
    print("Every quantity with two or more seeds on both sides lies within twice the seeds' "
          "spread.")
