"""Share of a film's list pairs whose two primaries lie in different thread blocks, by counting:
the engine runs each pass over contiguous blocks of the film's order, one per thread, so a pair
across two blocks is one where a thread reads what the other thread's block holds. Blocks here
are equal runs of the film's order (the engine balances them by list pairs: close to these).

    python3 bench/block_pairs.py FILM.h5 [--blocks 2] [--samples 2000] [--reach 0.15e-9] [--skin 1e-9]

Pairs: centre distance below the sum of the nominal radii plus reach and skin (the list's range),
periodic in x and y; primaries sampled at random, each against the whole film."""
import argparse

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("film")
    ap.add_argument("--blocks", type=int, default=2)
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--reach", type=float, default=0.15e-9)
    ap.add_argument("--skin", type=float, default=1e-9)
    a = ap.parse_args()
    with h5py.File(a.film, "r") as h:
        x = h["particles/all/position/value"][-1]
        r = h["particles/all/radius"][...]
        edges = h["particles/all/box/edges"][...]
    n = len(x)
    block = np.arange(n) * a.blocks // n
    rng = np.random.default_rng(3)
    rows = rng.choice(n, min(a.samples, n), replace=False)
    pairs = across = 0
    for i in rows:
        d = x - x[i]
        d[:, :2] -= edges[:2] * np.round(d[:, :2] / edges[:2])
        near = np.einsum("ij,ij->i", d, d) < (r + r[i] + a.reach + a.skin) ** 2
        near[i] = False
        pairs += near.sum()
        across += (near & (block != block[i])).sum()
    print(f"{a.film}: {n} primaries, {len(rows)} sampled, {a.blocks} blocks: "
          f"{pairs / len(rows):.2f} list pairs per primary, {100 * across / max(pairs, 1):.2f}% "
          f"across blocks")


if __name__ == "__main__":
    main()
