"""Summary of workflows/conventions: our physics against the authors' conventions on the same films.

    python3 summary.py OUT --seeds "1 2 3" --pressures "0.4 3.4" --settings "..."
"""
import argparse
import json
import os

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--seeds", required=True)
ap.add_argument("--pressures", required=True)
ap.add_argument("--settings", default="")
a = ap.parse_args()
OUT, SEEDS, PRESSURES = a.out, a.seeds.split(), a.pressures.split()


def released(seed, strength, physics, p):
    return os.path.join(OUT, f"release_{seed}_{strength}_{physics}_{p}")


def porosity(base, region):
    with open(f"{base}_{region}.json") as f:
        j = json.load(f)
    return np.nan if j.get("refused") else j["porosity"]


def psd(base):
    with h5py.File(f"{base}_psd.h5", "r") as f:
        region = f["results"]["region"][()] if "region" in f["results"] else b"?"
        return f["results"]["d50"][()], region


def broken(base):
    with h5py.File(f"{base}_fragments.h5", "r") as f:
        r = f["results"]
        return r["broken_fraction_normal"][()] + r["broken_fraction_tangential"][()], \
            r["broken_fraction_normal"][()]


def stat(values, scale=1.0, fmt="{:.3f}"):
    v = np.array(values, dtype=float) * scale
    ok = v[np.isfinite(v)]
    if len(ok) == 0:
        return "refused"
    s = fmt.format(ok.mean())
    if len(ok) > 1:
        s += " ± " + fmt.format(ok.std(ddof=1))
    if len(ok) < len(v):
        s += f" ({len(v) - len(ok)} refused)"
    return s


print("# Our physics against the authors' code's conventions, on the same films\n")
print(f"Settings: {a.settings}; seeds {', '.join(SEEDS)} (one deposited film each, the same film for "
      "both physics). Mean ± sample standard deviation over the seeds; 'authors - ours' is the "
      "mean and spread of the per-film differences.\n")
print("| quantity | pressure (MPa) | ours | authors' conventions | authors - ours |")
print("|---|---|---|---|---|")
for p in PRESSURES:
    for region in ["all", "bulk"]:
        o = [porosity(released(s, "15", "ours", p), region) for s in SEEDS]
        t = [porosity(released(s, "15", "authors", p), region) for s in SEEDS]
        print(f"| porosity after release, 15 GPa, {'whole film' if region == 'all' else 'bulk'} "
              f"| {p} | {stat(o)} | {stat(t)} | {stat(np.subtract(t, o), fmt='{:+.4f}')} |")
    o = [psd(released(s, "15", "ours", p))[0] for s in SEEDS]
    t = [psd(released(s, "15", "authors", p))[0] for s in SEEDS]
    print(f"| d50 of Q2, 15 GPa (nm) | {p} | {stat(o, 1e9, '{:.1f}')} | {stat(t, 1e9, '{:.1f}')} | "
          f"{stat(np.subtract(t, o), 1e9, '{:+.1f}')} |")
    for g in ["4.2", "15"]:
        o = [broken(released(s, g, "ours", p))[0] for s in SEEDS]
        t = [broken(released(s, g, "authors", p))[0] for s in SEEDS]
        print(f"| bridges broken, {g} GPa (%) | {p} | {stat(o, 100, '{:.2f}')} | "
              f"{stat(t, 100, '{:.2f}')} | {stat(np.subtract(t, o), 100, '{:+.2f}')} |")
    o = [broken(released(s, "4.2", "ours", p)) for s in SEEDS]
    t = [broken(released(s, "4.2", "authors", p)) for s in SEEDS]
    print(f"| of them in normal mode, 4.2 GPa (%) | {p} | "
          f"{stat([b[1] / b[0] if b[0] > 0 else np.nan for b in o], 100, '{:.0f}')} | "
          f"{stat([b[1] / b[0] if b[0] > 0 else np.nan for b in t], 100, '{:.0f}')} | |")
