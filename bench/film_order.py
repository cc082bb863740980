"""A film with its primaries in another order, for measuring what the order costs the engine:
the same primaries, radii, aggregates and ids, rows permuted (the physics does not depend on the
order; only the sums' rounding and the memory access do).

    python3 bench/film_order.py FILM.h5 OUT.h5 [--order morton|aggregates|height|random]

morton: Z-order of the positions (21 bits an axis over the film's extent), the order LIGGGHTS and
LAMMPS sort their atoms into; aggregates: each aggregate's primaries together in their own
order, the aggregates in Z-order of their centroids (minimum image ignored: an aggregate
across the box's edge is placed by its mean position); height: each aggregate's primaries
together, the aggregates by the height of their centroids (the order a deposition gives, as
the lowest aggregates arrive first; a film tiled from copies of a smaller one is in tile order
until reordered so); random: a fixed shuffle (seed 1). Reads and writes
the files written by filmdem's tools (`/particles/all`: id, position, radius, aggregate, and
velocity where present); refuses a film with bridges or contact history stored, whose indices
would need renumbering."""
import argparse
import shutil
import sys

import h5py
import numpy as np


def spread(v):
    """The 21 low bits of v spread to every third bit."""
    v = v & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("film")
    ap.add_argument("out")
    ap.add_argument("--order", choices=("morton", "aggregates", "height", "random"),
                    default="morton")
    a = ap.parse_args()
    with h5py.File(a.film, "r") as h:
        if "connectivity" in h or "filmdem/contact_history" in h:
            sys.exit(f"film_order: {a.film}: has bridges or contact history (indices into the rows)")
    shutil.copy(a.film, a.out + ".tmp")
    with h5py.File(a.out + ".tmp", "r+") as h:
        g = h["particles/all"]
        x = g["position/value"][-1]
        if a.order in ("morton", "aggregates"):
            p = x
            if a.order == "aggregates":
                agg = g["aggregate"][...]
                _, inverse, counts = np.unique(agg, return_inverse=True, return_counts=True)
                centre = np.zeros((len(counts), 3))
                np.add.at(centre, inverse, x)
                p = (centre / counts[:, None])[inverse]
            lo, hi = p.min(0), p.max(0)
            q = ((p - lo) / np.maximum(hi - lo, 1e-30) * (2**21 - 1)).astype(np.uint64)
            code = spread(q[:, 0]) | (spread(q[:, 1]) << np.uint64(1)) | (spread(q[:, 2]) << np.uint64(2))
            order = np.argsort(code, kind="stable")  # stable: members keep their film order
        elif a.order == "height":
            _, inverse, counts = np.unique(g["aggregate"][...], return_inverse=True,
                                           return_counts=True)
            height = np.zeros(len(counts))
            np.add.at(height, inverse, x[:, 2])
            order = np.argsort((height / counts)[inverse], kind="stable")
        else:
            order = np.random.default_rng(1).permutation(len(x))
        for name in ("id", "radius", "aggregate"):
            g[name][...] = g[name][...][order]
        for name in ("position", "velocity"):
            if name in g:
                v = g[name + "/value"][...]
                g[name + "/value"][...] = v[:, order]
    shutil.move(a.out + ".tmp", a.out)
    d = lambda y: np.median(np.linalg.norm(np.diff(y, axis=0), axis=1))
    print(f"{a.out}: {len(x)} primaries in {a.order} order; median distance of consecutive "
          f"primaries {d(x[order]) * 1e9:.1f} nm (film order {d(x) * 1e9:.1f} nm)")


if __name__ == "__main__":
    main()
