"""porosity and psd on a box periodic in x, y and z (a bulk packing, as other codes write them),
against exact references on a simple cubic lattice of equal spheres 1 nm apart: the porosity
1 - (4/3 pi a^3)/L^3, the largest pore (the sphere in the cube's centre) and the pore-size field
computed independently here: the largest sphere containing p is the centre c of largest R(c)
subject to |c - p| <= R(c), R(c) the distance from c to the nearest lattice sphere (exact, from
the lattice), found by exhaustive search on a grid zoomed in around the best candidate; the pore
points are a midpoint grid of the cell's octant, each sorted triple standing for its permutations
(the lattice's symmetry), so the reference has no sampling noise (14 or 24 points per half cell
give d50 within 0.3% of each other)."""
import json
import os

import numpy as np

from common import finish, run, test, tmpdir, tool, write_film_h5py

D = tmpdir()
L, A, K = 20e-9, 9.5e-9, 4  # lattice spacing, sphere radius, cells per edge
FILM = os.path.join(D, "lattice.h5")
pos = np.array([[(i + 0.5) * L, (j + 0.5) * L, (k + 0.5) * L]
                for i in range(K) for j in range(K) for k in range(K)])
write_film_h5py(FILM, pos, np.full(len(pos), A), aggregate=np.arange(len(pos)),
                boundary=("periodic", "periodic", "periodic"), edges=(K * L,) * 3)


def R(c):
    """Distance from centres c (..., 3) to the surface of the nearest lattice sphere."""
    u = c / L - 0.5
    return np.linalg.norm((u - np.round(u)) * L, axis=-1) - A


def largest_sphere(p, n=21, zoom=6, levels=7):
    best_r, centre, span = 0.0, p.copy(), L
    for _ in range(levels):
        g = np.linspace(-span, span, n)
        c = centre + np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
        r = R(c)
        ok = np.linalg.norm(c - p, axis=1) <= r
        if not ok.any():
            break
        k = np.argmax(np.where(ok, r, -1))
        best_r, centre, span = max(best_r, r[k]), c[k], span / zoom
    return 2 * best_r


def reference(m=14, d_min=1e-9):
    h = 0.5 * L / m
    d, w = [], []
    for i in range(m):
        for j in range(i, m):
            for k in range(j, m):
                p = 0.5 * L + h * (np.array([i, j, k]) + 0.5)
                if R(p) <= 0:
                    continue
                d.append(largest_sphere(p))
                w.append(6 if i != j and j != k else (3 if i != j or j != k else 1))
    d, w = np.array(d), np.array(w, dtype=float)

    def quantile(weight_power, q):
        keep = d >= d_min
        order = np.argsort(d[keep])
        x, ww = d[keep][order], (w[keep] * d[keep] ** (-weight_power))[order]
        return x[np.searchsorted(np.cumsum(ww) / ww.sum(), q)]
    out = {"d_max": d.max()}
    for name, q in [("d2.5", 0.025), ("d25", 0.25), ("d50", 0.5), ("d75", 0.75), ("d97.5", 0.975)]:
        out[name], out[name + "_volume"] = quantile(1, q), quantile(0, q)
    return out


@test
def porosity_of_a_periodic_lattice_is_exact():
    out, _ = run([tool("porosity"), FILM, "--target-error", "5e-4", "--json", "-q"])
    p = json.loads(out)
    exact = 1 - 4 / 3 * np.pi * A ** 3 / L ** 3
    assert abs(p["porosity"] - exact) < 4 * p["standard_error"], (p["porosity"], exact)
    assert np.isclose(p["zmin"], 0) and np.isclose(p["zmax"], K * L)  # the whole box


@test
def pore_sizes_of_a_periodic_lattice_match_the_exhaustive_reference():
    out, _ = run([tool("psd"), FILM, "--tolerance", "0.001", "--min-points", "20000", "--json",
                  "-q"])
    got, ref = json.loads(out), reference()
    exact_max = 2 * (np.sqrt(3) * L / 2 - A)  # the sphere in the cube's centre
    assert abs(ref["d_max"] - exact_max) < 1e-3 * exact_max, (ref["d_max"], exact_max)
    assert abs(got["d_max"] - exact_max) < 0.01 * exact_max, (got["d_max"], exact_max)
    # Both reported distributions at every quantile of the paper's Fig. 4b.
    for name in ["d2.5", "d25", "d50", "d75", "d97.5"]:
        for key in [name, name + "_volume"]:
            assert abs(got[key] - ref[key]) < 0.02 * ref[key], (key, got[key], ref[key])


finish()
