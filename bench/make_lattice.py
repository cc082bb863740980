#!/usr/bin/env python3
"""Writes a body-centred cubic lattice of touching 10 nm spheres as a text sphere list (nm)."""
import math
import sys

d = 10.0
a = 2 * d / math.sqrt(3)
with open(sys.argv[1], "w") as f:
    for i in range(7):
        for j in range(7):
            for k in range(17):
                for b in [(0, 0, 0), (0.5, 0.5, 0.5)]:
                    x, y, z = ((i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a + d)
                    f.write(f"{x:.6f} {y:.6f} {z:.6f} {d / 2}\n")
