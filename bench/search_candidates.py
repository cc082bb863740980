"""Candidates the neighbour search reads per primary, by counting: the engine's cell grid (cells
as wide as the largest pair range, the 27 around a primary's) against a second grid for the
largest primaries (a primary of the other grid scans its own cells, as wide as its grid's largest
pair range, and the large primaries' grid with the full cut; a large primary scans all with the
full cut). The same pairs are found either way; this counts what each reads.

    python3 bench/search_candidates.py FILM.h5 [--samples 1500] [--reach 0.15e-9] [--skin 1e-9]

--reach: the list's range beyond contact (0.15 nm the contact offset of the contacts-only set;
1.5e-9 with adhesion). Contact radius = radius + 0.075 nm. Periodic in x and y (a square box)."""
import argparse

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("film")
    ap.add_argument("--samples", type=int, default=1500)
    ap.add_argument("--reach", type=float, default=0.15e-9)
    ap.add_argument("--skin", type=float, default=1e-9)
    a = ap.parse_args()
    with h5py.File(a.film, "r") as h:
        x = h["particles/all/position/value"][-1]
        r = h["particles/all/radius"][...] + 0.075e-9
        edges = h["particles/all/box/edges"][...]
    lo_z = x[:, 2].min()

    def candidates(rows, members, cut):
        n = np.maximum((edges[:2] / cut).astype(int), 1)
        h_xy = edges[:2] / n
        c = np.empty((len(x), 3), dtype=int)
        c[:, :2] = np.floor(x[:, :2] / h_xy).astype(int) % n
        c[:, 2] = np.floor((x[:, 2] - lo_z) / cut).astype(int)
        total = 0
        for i in rows:
            d = c[members] - c[i]
            d[:, :2] = (d[:, :2] + 1) % n - 1  # neighbouring cells across the periodic edge
            total += np.all(np.abs(d) <= 1, axis=1).sum()
        return total / max(len(rows), 1)

    rng = np.random.default_rng(2)
    rows = rng.choice(len(x), min(a.samples, len(x)), replace=False)
    every = np.ones(len(x), bool)
    cut = 2 * r.max() + a.reach + a.skin
    print(f"{a.film}: {len(x)} primaries, {len(rows)} sampled")
    print()
    print("| grid | large primaries | candidates per primary |")
    print("|---|---|---|")
    print(f"| one, cells {cut * 1e9:.1f} nm | | {candidates(rows, every, cut):.1f} |")
    for q in (90, 95, 98):
        split = np.percentile(r, q)
        small = r <= split
        cut_small = 2 * split + a.reach + a.skin
        rs, rb = rows[small[rows]], rows[~small[rows]]
        per_small = candidates(rs, small, cut_small) + candidates(rs, ~small, cut)
        per_large = candidates(rb, every, cut)
        mean = (per_small * len(rs) + per_large * len(rb)) / len(rows)
        print(f"| two, cells {cut_small * 1e9:.1f} and {cut * 1e9:.1f} nm | contact radius above "
              f"{split * 1e9:.2f} nm ({100 * (~small).mean():.0f}%) | {mean:.1f} |")


if __name__ == "__main__":
    main()
