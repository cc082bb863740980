"""Summary of workflows/film-size: every quantity against the film's areal density and box width,
mean and sample standard deviation over the seeds, the smallest converged film, and the cost.

    python3 summary.py OUT --films "12500_250_1 ..." --pressures "0.4 3.4" --settings "..."
"""
import argparse
import glob
import json
import os

import h5py
import numpy as np

from stage_times import segments

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--films", required=True)
ap.add_argument("--pressures", required=True)
ap.add_argument("--settings", default="")
a = ap.parse_args()
OUT, PRESSURES = a.out, a.pressures.split()
films = [f.split("_") for f in a.films.split()]
sizes = sorted({(int(d), int(w)) for d, w, _ in films}, key=lambda s: (s[1], s[0]))
seeds = {s: sorted({int(x) for d, w, x in films if (int(d), int(w)) == s}) for s in sizes}


def base(size, seed, strength, p):
    return os.path.join(OUT, f"release_{size[0]}_{size[1]}_{seed}_{strength}_{p}")


def porosity(b, region):
    with open(f"{b}_{region}.json") as f:
        j = json.load(f)
    return np.nan if j.get("refused") else j["porosity"]


def d50(b):
    with h5py.File(f"{b}_psd.h5", "r") as f:
        return f["results"]["d50"][()]


def broken(b):
    with h5py.File(f"{b}_fragments.h5", "r") as f:
        r = f["results"]
        return r["broken_fraction_normal"][()] + r["broken_fraction_tangential"][()]


def seconds(size, seed, strength):
    """Wall-clock time of one film's chain for one strength (its deposition, equilibration, one
    descent and every release), from the stages' recorded start and end times; None where a
    stage's time is unknown."""
    tag = f"{size[0]}_{size[1]}_{seed}"
    total = 0.0
    for path in [os.path.join(OUT, f"film_{tag}.h5.time")] + \
            glob.glob(os.path.join(OUT, f"*_{tag}_{strength}*.time")):
        pairs = segments(path)
        if pairs is None:
            return None
        total += sum(end - start for start, end in pairs)
    return total


QUANTITIES = [
    ("porosity after release, whole film, 15 GPa", lambda b: porosity(b, "all"), "15", 1, "{:.4f}"),
    ("porosity after release, bulk, 15 GPa", lambda b: porosity(b, "bulk"), "15", 1, "{:.4f}"),
    ("d50 of Q2, 15 GPa (nm)", d50, "15", 1e9, "{:.1f}"),
    ("bridges broken, 4.2 GPa (%)", broken, "4.2", 100, "{:.2f}"),
]


def label(size):
    return f"{size[0]:,}/um^2, {size[1]} nm ({round(size[0] * size[1] ** 2 / 1e6):,} primaries)"


print("# Film size as an accuracy knob\n")
print(f"Settings: {a.settings}. Mean ± sample standard deviation over the seeds (n in brackets); "
      "'converged' marks the smallest film whose mean lies within the spread of the next larger "
      "one along the same axis (density at a fixed box, width at a fixed density).\n")
for name, get, strength, scale, fmt in QUANTITIES:
    for p in PRESSURES:
        print(f"\n**{name}, {p} MPa**\n\n| film | value | seeds |\n|---|---|---|")
        stats = {}
        for size in sizes:
            v = []
            for s in seeds[size]:
                try:
                    v.append(get(base(size, s, strength, p)) * scale)
                except (OSError, KeyError):
                    pass
            v = np.array(v, dtype=float)
            ok = v[np.isfinite(v)]
            stats[size] = (ok.mean() if len(ok) else np.nan, ok.std(ddof=1) if len(ok) > 1 else np.nan)
            cell = ("refused" if len(v) else "not run yet") if not len(ok) else fmt.format(
                ok.mean()) + (" ± " + fmt.format(stats[size][1]) if len(ok) > 1 else "")
            if len(ok) < len(v):
                cell += f" ({len(v) - len(ok)} without a bulk)"
            print(f"| {label(size)} | {cell} | {len(v)} |")
        for axis, key in [("density", lambda s: s[1]), ("width", lambda s: s[0])]:
            groups = {}
            for s in sizes:
                groups.setdefault(key(s), []).append(s)
            for fixed, members in groups.items():
                members.sort(key=(lambda s: s[0]) if axis == "density" else (lambda s: s[1]))
                if len(members) < 2:
                    continue
                conv = next((m for m, n in zip(members, members[1:])
                             if np.isfinite(stats[n][1]) and
                             abs(stats[m][0] - stats[n][0]) <= stats[n][1]), None)
                print(f"\nconverged along {axis}: " + (label(conv) if conv else
                                                     "not within the films run"))
print("\n**Cost: wall-clock time of one film's chain (deposit, equilibrate, one descent, the "
      "releases), 15 GPa, median over the seeds whose chain has ended with every stage's "
      "time recorded**\n\n"
      "| film | time (min) | seeds |\n|---|---|---|")
for size in sizes:
    t = [seconds(size, s, "15") for s in seeds[size]
         if os.path.exists(base(size, s, "15", PRESSURES[-1]) + "_all.json")]
    t = [x for x in t if x is not None]
    print(f"| {label(size)} | {np.median(t) / 60:.1f} | {len(t)} |" if t else
          f"| {label(size)} | not run yet | 0 |")
