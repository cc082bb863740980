"""Why the deposited film is lower than the paper's: deposit 600,000 primaries on 2 x 2 um (the
paper's film) with each candidate cause changed in turn, several seeds, and print the height by
several definitions with the porosity it implies.

    python3 bench/film_height.py BUILD_DIR [--primaries 600000] [--seeds 3]

Heights: the highest primary top (what `deposit` reports), the 99th and 90th percentiles of the
primary tops, and the mean top of the highest primary in 100 x 100 nm columns (a surface height).
Porosity 1 - V_p / (A h) for the highest top."""
import argparse
import os
import subprocess
import tempfile
import time

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("build")
ap.add_argument("--primaries", type=int, default=600000)
ap.add_argument("--seeds", type=int, default=3)
ap.add_argument("--only", default="", help="run only the candidates whose label contains this")
a = ap.parse_args()
D = tempfile.mkdtemp(prefix="film_height_")
BOX = 2e-6

CANDIDATES = [
    ("defaults (median 9 nm, gsd 1.45, 5-20 nm; N median 35, gsd 1.6, 13-128)", []),
    ("aggregate sizes narrower (N gsd 1.3)", ["--n-gsd", "1.3"]),
    ("aggregate sizes wider (N gsd 2.0)", ["--n-gsd", "2.0"]),
    ("aggregate sizes wider (N gsd 2.5)", ["--n-gsd", "2.5"]),
    ("all aggregates of 35 primaries", ["--size", "35"]),
    ("all aggregates of 128 primaries", ["--size", "128"]),
    ("primaries less truncated (4-30 nm)", ["--dp-min", "4", "--dp-max", "30"]),
    ("primaries narrower (gsd 1.2)", ["--dp-gsd", "1.2"]),
    ("primaries of 9 nm only", ["--dp-gsd", "1.0001"]),
    ("fractal dimension 1.6", ["--df", "1.6"]),
    ("N uniform in 13-128 (number median 70)", "uniform"),
]


def size_list(seed):
    """Aggregate sizes drawn uniformly from 13-128, enough for the film."""
    path = os.path.join(D, f"uniform_{seed}.txt")
    rng = np.random.default_rng(seed)
    np.savetxt(path, rng.integers(13, 129, size=a.primaries // 13 + 100), fmt="%d")
    return ["--size-list", path]


def heights(path):
    with h5py.File(path, "r") as f:
        x = f["particles/all/position/value"][-1]
        r = f["particles/all/radius"][()]
    top = x[:, 2] + r
    cols = np.floor(x[:, :2] / 100e-9).astype(int)
    key = cols[:, 0] * 1000 + cols[:, 1]
    order = np.lexsort((top, key))
    last = np.r_[key[order][1:] != key[order][:-1], True]
    surface = top[order][last].mean()
    vp = (4 / 3 * np.pi * r ** 3).sum()
    return top.max(), np.percentile(top, 99), np.percentile(top, 90), surface, \
        1 - vp / (BOX * BOX * top.max())


print(f"{a.primaries} primaries on {BOX * 1e6:.0f} x {BOX * 1e6:.0f} um, {a.seeds} seeds, mean "
      "(min-max); heights in um\n")
print("| candidate | highest top | 99% of tops | 90% of tops | surface (100 nm columns) | "
      "porosity (highest top) | time per film (s) |")
print("|---|---|---|---|---|---|---|")
for label, extra in CANDIDATES:
    if a.only not in label:
        continue
    rows, times = [], []
    for seed in range(1, a.seeds + 1):
        out = os.path.join(D, "film.h5")
        t0 = time.time()
        args = size_list(seed) if extra == "uniform" else extra
        subprocess.run([os.path.join(a.build, "deposit"), "--primaries", str(a.primaries),
                        "--box", f"{BOX},{BOX}", "--seed", str(seed), "-q", "-o", out, *args],
                       check=True)
        times.append(time.time() - t0)
        rows.append(heights(out))
    v = np.array(rows)
    cell = [f"{v[:, k].mean() * 1e6:.2f} ({v[:, k].min() * 1e6:.2f}-{v[:, k].max() * 1e6:.2f})"
            for k in range(4)]
    print(f"| {label} | " + " | ".join(cell) +
          f" | {v[:, 4].mean():.3f} | {np.median(times):.1f} |", flush=True)
