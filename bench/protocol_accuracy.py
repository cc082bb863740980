#!/usr/bin/python3
"""Accuracy against time of the compaction protocol (docs/accuracy.md).

One small deposited film is equilibrated once; then, one knob at a time (wall speed, time step,
neighbour skin, adhesion-table resolution), it is compacted to one target pressure and released,
and the film porosity after release is compared with the most accurate setting of that knob.

    bench/protocol_accuracy.py [BUILD_DIR] [--primaries N] [--quick]

Prints a Markdown table: knob, value, porosity after release, difference from the most accurate
run of the knob, wall-clock time of compact + release (median of --repeats runs).
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import h5py

ap = argparse.ArgumentParser()
ap.add_argument("build", nargs="?", default="build")
ap.add_argument("--primaries", type=int, default=400)
ap.add_argument("--box", default="2e-7,2e-7")
ap.add_argument("--target", type=float, default=1e6, help="target pressure (Pa)")
ap.add_argument("--speed", type=float, default=5.0, help="wall speed of the non-speed rows (m/s)")
ap.add_argument("--repeats", type=int, default=1, help="timing repeats (median)")
ap.add_argument("--quick", action="store_true", help="fewer rows (a smoke run)")
ap.add_argument("--threads", default="2")
ap.add_argument("--seeds", type=int, default=3, help="films averaged per row (the outcome of one "
                "small film is chaotic: any perturbation moves it by about a percent)")
ap.add_argument("--knob", help="run only the knob whose name starts with this (e.g. 'wall')")
ap.add_argument("--values", help="comma-separated values for --knob (the last is the reference)")
args = ap.parse_args()
B = args.build
T = tempfile.mkdtemp(prefix="filmdem_protocol_accuracy_")
# The release of the paper (250 nm, 200 ns steady) is scaled down with the film (see the doc):
# the compacted film is some 50 nm thick and springs back by a few nm.
RELEASE = ["--release-height", "20e-9", "--steady-time", "20e-9", "--porosity-tolerance", "1e-3"]
COMMON = ["-q", "--threads", args.threads, "--observe-every", "200"]


def run(cmd):
    subprocess.run(cmd, check=True)


def porosity_after(path):
    with h5py.File(path, "r") as f:
        return float(f["observables/porosity_film/value"][-1])


equilibrated = []
for seed in range(1, args.seeds + 1):
    film = os.path.join(T, f"film{seed}.h5")
    eq = os.path.join(T, f"eq{seed}.h5")
    run([f"{B}/deposit", "--primaries", str(args.primaries), "--box", args.box, "--n-median", "16",
         "--size", "16", "--dp-min", "8", "--dp-max", "12", "--seed", str(seed), "-q", "-o", film])
    run([f"{B}/dem-run", "equilibrate", film, "--ke-window", "5e-9", "-o", eq] + COMMON)
    equilibrated.append(eq)


def compact_release(extra, speed):
    """Mean porosity after release over the films, its standard error, median time per film."""
    c = os.path.join(T, "c.h5")
    r = os.path.join(T, "r.h5")
    phis, times = [], []
    for eq in equilibrated:
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            run([f"{B}/dem-run", "compact", eq, "--target-pressure", str(args.target),
                 "--wall-speed", str(speed), "-o", c] + COMMON + extra)
            run([f"{B}/dem-run", "release", c, "--wall-speed", str(speed), "-o", r] + COMMON +
                RELEASE + extra)
            times.append(time.perf_counter() - t0)
        phis.append(porosity_after(r))
    se = statistics.stdev(phis) / len(phis) ** 0.5 if len(phis) > 1 else float("nan")
    return statistics.mean(phis), se, statistics.median(times)


dt0 = 5e-13
knobs = [
    ("wall speed (m/s)", [20, 10, 5, 2, 1, 0.5], lambda v: ([], v), 0.5),
    ("time step (x 5e-13 s)", [1, 0.5, 0.25], lambda v: (["--dt", str(v * dt0)], args.speed), 0.25),
    ("neighbour skin (nm)", [4, 2, 1, 0.5, 0.25], lambda v: (["--skin", str(v * 1e-9)], args.speed), 0.25),
    ("table points", [100, 200, 450, 1800], lambda v: (["--table.points", str(v)], args.speed), 1800),
]
if args.quick:
    knobs = [(n, vals[:2], f, vals[1]) for n, vals, f, _ in knobs]
if args.knob:
    knobs = [k for k in knobs if k[0].startswith(args.knob)]
    if args.values:
        vals = [float(v) for v in args.values.split(",")]
        knobs = [(n, vals, f, vals[-1]) for n, _, f, _ in knobs]

print(f"Films: {args.seeds} x {args.primaries} primaries (seeds 1..{args.seeds}), box {args.box} m, "
      f"target {args.target:g} Pa, other rows at {args.speed:g} m/s; threads {args.threads}; "
      f"release 20 nm, steady 20 ns, tolerance 1e-3.")
print()
print("| knob | value | porosity after release (mean) | standard error | difference from most "
      "accurate | time per film (s) |")
print("|---|---|---|---|---|---|")
for name, values, setting, best in knobs:
    rows = {}
    for v in values:
        extra, speed = setting(v)
        rows[v] = compact_release(extra, speed)
        sys.stderr.write(f"{name} {v}: {rows[v]}\n")
    ref = rows[best][0]
    for v in values:
        phi, se, t = rows[v]
        print(f"| {name} | {v:g} | {phi:.4f} | {se:.4f} | {phi - ref:+.4f} | {t:.1f} |")
    sys.stdout.flush()
