#!/usr/bin/env python3
"""The cost model of docs/scaling.md: predicted time of the paper's full run on P ranks.
Measured inputs come from bench/mpi_scaling.sh (rate, bytes per ghost, redistribution per build);
the others are assumptions, stated in the doc. Usage: bench/scaling_model.py [RATE] [MS_PER_BUILD_100K]"""
import math
import sys

rate = float(sys.argv[1]) if len(sys.argv) > 1 else 4.58e6      # particle-steps/s per core
build_ms_100k = float(sys.argv[2]) if len(sys.argv) > 2 else 16  # redistribution, ms per build
N, L, w = 600_000, 2000.0, 46.0                  # primaries, box (nm), ghost layer (nm)
steps = 1.6e13 / N                               # the paper's run
# Per ghost and step: 72 B of state out for the ghosts the lists read, and the forces of the
# pairs and bridges across ranks back (measured: 133 kB per step and rank for 6,450 ghosts);
# 8 neighbours x 2 messages + a reduction.
bytes_per_ghost, bandwidth, latency, messages = 21, 10e9, 2e-6, 24
steps_per_build, build_share, waiting = 200, 0.15, 1.05
redistribution = build_ms_100k * 1e-3 * N / 100_000 / steps_per_build
print("| cores (ranks) | column | ghosts per owned | compute per step | exchange per step and rank "
      "| redistribution per step | efficiency | full run | without the per-build passes |")
print("|---|---|---|---|---|---|---|---|---|")
for P in (16, 64, 256):
    a = L / math.sqrt(P)
    g = ((a + 2 * w) ** 2 - a * a) / (a * a)
    compute = N / P / rate
    ghosts = compute * build_share * g
    volume = g * N / P * bytes_per_ghost
    exchange = volume / bandwidth + messages * latency
    step = (compute + ghosts + exchange + redistribution) * waiting
    lean = (compute + ghosts + exchange) * waiting
    t = steps * step
    human = f"{t / 86400:.1f} days" if t > 2 * 86400 else f"{t / 3600:.0f} h"
    side = int(round(math.sqrt(P)))
    print(f"| {P} ({side} x {side}) | {a:.0f} nm | {g:.2f} | {compute * 1e3:.2f} ms + ghosts "
          f"{ghosts * 1e3:.2f} ms | {volume / 1e6:.2f} MB, {exchange * 1e3:.2f} ms | "
          f"{redistribution * 1e3:.2f} ms | {100 * compute / step:.0f}% | {human} | "
          f"{100 * compute / lean:.0f}%, {steps * lean / 3600:.0f} h |")
