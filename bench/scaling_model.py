#!/usr/bin/env python3
"""The cost model of docs/scaling.md: predicted time and memory per rank of the paper's full run
(and of a film of four times its area) on P ranks in square columns. Measured inputs come from
bench/mpi_scaling.sh, bench/mpi_paired.sh and bench/mpi_memory.sh (rate, bytes per ghost,
redistribution per held primary and build, memory per held primary); the others are assumptions,
stated in the doc. Usage: bench/scaling_model.py [RATE] [US_PER_HELD_PRIMARY_AND_BUILD]"""
import math
import sys

rate = float(sys.argv[1]) if len(sys.argv) > 1 else 6.2e6  # particle-steps/s per core
build_us = float(sys.argv[2]) if len(sys.argv) > 2 else 0.2  # redistribution per held primary
w = 46.0                                     # ghost layer (nm), radii up to 20 nm
steps = 1.6e13 / 600_000                     # the paper's run: 2.7e7 steps
# Per ghost and step: 72 B of state out for the ghosts the lists read, and the forces of the
# pairs and bridges across ranks back (measured: 133 kB per step and rank for 6,450 ghosts);
# 8 neighbours x 2 messages + a reduction.
bytes_per_ghost, bandwidth, latency, messages = 21, 10e9, 2e-6, 24
steps_per_build, build_share, waiting = 200, 0.15, 1.05
# Memory: a rank's process and MPI (measured 28 MB), 1.3 kB per held primary (measured, deposited
# film), and at setup the input of a released film with bridges and contact history, 1.3 kB per
# primary (its size on disk, assumed the size parsed): rank 0 parses it whole; every other rank
# receives the rows of the primaries it holds.
base_mb, held_kb, input_kb = 28, 1.3, 1.3

print("| film | cores (ranks) | column | ghosts per owned | compute per step | exchange per step "
      "and rank | redistribution per step | efficiency | full run | memory per rank: running / "
      "at setup | rank 0 at setup |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for name, N, L in (("paper's, 2 x 2 um", 600_000, 2000.0), ("4 x 4 um", 2_400_000, 4000.0)):
    for P in (16, 64, 256):
        a = L / math.sqrt(P)
        g = ((a + 2 * w) ** 2 - a * a) / (a * a)
        held = N / P * (1 + g)
        compute = N / P / rate
        ghosts = compute * build_share * g
        volume = g * N / P * bytes_per_ghost
        exchange = volume / bandwidth + messages * latency
        redistribution = build_us * 1e-6 * held / steps_per_build
        step = (compute + ghosts + exchange + redistribution) * waiting
        t = steps * step
        human = f"{t / 86400:.1f} days" if t > 2 * 86400 else f"{t / 3600:.0f} h"
        running = base_mb + held_kb * held / 1e3
        setup = running + input_kb * held / 1e3
        setup_root = running + input_kb * N / 1e3
        side = int(round(math.sqrt(P)))
        print(f"| {name} | {P} ({side} x {side}) | {a:.0f} nm | {g:.2f} | {compute * 1e3:.2f} ms + "
              f"ghosts {ghosts * 1e3:.2f} ms | {volume / 1e6:.2f} MB, {exchange * 1e3:.2f} ms | "
              f"{redistribution * 1e3:.3f} ms | {100 * compute / step:.0f}% | {human} | "
              f"{running:.0f} MB / {setup:.0f} MB | {setup_root / 1e3:.1f} GB |")
