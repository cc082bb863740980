"""porosity, psd and fragments from the command line: output formats, determinism, bad input."""
import json
import os

import h5py
import numpy as np

from common import finish, run, test, tmpdir, tool, write_film_h5py

D = tmpdir()
FILM = os.path.join(D, "film.h5")
run([tool("deposit"), "--aggregates", "150", "--box", "3e-7,3e-7", "--seed", "6", "-q", "-o", FILM])


def json_of(args):
    out, _ = run(args + ["--json"])
    return json.loads(out)


@test
def json_keys_are_stable_and_tsv_has_a_header():
    p = json_of([tool("porosity"), FILM, "--target-error", "2e-3"])
    for k in ["porosity", "standard_error", "zmin", "zmax", "particle_volume", "equivalent_volume", "samples"]:
        assert k in p, k
    assert 0.9 < p["porosity"] < 1 and p["standard_error"] <= 2e-3
    assert np.isclose(p["equivalent_volume"], p["particle_volume"] / (1 - p["porosity"]))
    q = json_of([tool("psd"), FILM, "--tolerance", "0.02", "--min-points", "500", "--batch", "250"])
    for k in ["d2.5", "d25", "d50", "d75", "d97.5", "d_max", "samples"]:
        assert k in q, k
    assert q["d2.5"] <= q["d25"] <= q["d50"] <= q["d75"] <= q["d97.5"] <= q["d_max"]
    out, _ = run([tool("porosity"), FILM, "--samples", "20000"])
    head, row = out.decode().strip().split("\n")
    assert head.split("\t")[:3] == ["region", "porosity", "standard_error"]
    assert len(head.split("\t")) == len(row.split("\t"))


@test
def results_files_hold_the_full_result_and_provenance():
    res = os.path.join(D, "psd.h5")
    run([tool("psd"), FILM, "--tolerance", "0.02", "--min-points", "500", "--batch", "250", "-o", res])
    with h5py.File(res) as f:
        q2 = f["results/Q2"][:]
        assert f["results/diameter"].attrs["unit"] == "m"
        assert np.all(np.diff(q2) >= 0) and np.isclose(q2[-1], 1.0)
        tools = [f["parameters/provenance"][k].attrs["tool"] for k in sorted(f["parameters/provenance"])]
        assert tools == ["deposit", "psd"], tools


@test
def results_do_not_depend_on_the_thread_count():
    for t in (["porosity", FILM, "--samples", "200000"],
              ["psd", FILM, "--tolerance", "0.05", "--min-points", "300", "--batch", "150"]):
        a = json_of([tool(t[0])] + t[1:] + ["--threads", "1"])
        b = json_of([tool(t[0])] + t[1:] + ["--threads", "2"])
        assert a == b, (a, b)


@test
def regions_outside_the_film_or_without_pores_are_errors():
    _, err = run([tool("porosity"), FILM, "--zmin", "1e-5", "--zmax", "2e-5"], expect=1)
    assert "outside the film" in err
    _, err = run([tool("porosity"), FILM, "--zmin", "2e-7", "--zmax", "1e-7"], expect=2)
    assert "--zmax" in err
    _, err = run([tool("porosity"), FILM, "--region", "walls"], expect=1)
    assert "wall" in err
    # A region packed solid with overlapping spheres: psd finds no pore space.
    pos = [[x, y, z] for x in np.arange(0, 1e-7, 5e-9) for y in np.arange(0, 1e-7, 5e-9)
           for z in np.arange(5e-9, 5e-8, 5e-9)]
    dense = os.path.join(D, "dense.h5")
    write_film_h5py(dense, pos, [5e-9] * len(pos), edges=(1e-7, 1e-7, 6e-8))
    _, err = run([tool("psd"), dense, "--zmin", "1e-8", "--zmax", "4e-8"], expect=1)
    assert "no pore space" in err, err


@test
def fragments_reports_counts_and_refuses_a_film_without_bridges():
    _, err = run([tool("fragments"), FILM], expect=1)
    assert "no sinter bridges" in err, err
    path = os.path.join(D, "bridged.h5")
    pos = [[i * 1e-8, 5e-8, 2e-8] for i in range(6)]
    write_film_h5py(path, pos, [5e-9] * 6, bridges=[[0, 1], [1, 2], [2, 3], [3, 4], [4, 5]])
    with h5py.File(path, "a") as f:
        f["connectivity/sinter_bridge_state/status"][2] = 1
        f["connectivity/sinter_bridge_state/status"][4] = 2
        f["connectivity/sinter_bridge_state/break_position"][2] = [3e-8, 5e-8, 2e-8]
    r = json_of([tool("fragments"), path])
    assert r["aggregates"] == 3 and r["bridges_initial"] == 5
    assert r["bridges_broken_normal"] == 1 and r["bridges_broken_tangential"] == 1
    assert r["median_size"] == 2 and np.isclose(r["single_fraction"], 1 / 3)


@test
def an_external_sphere_list_goes_through_porosity_and_psd():
    # A user's own packing: text x y z r in nm, converted, then analysed.
    rng = np.random.default_rng(3)
    txt = os.path.join(D, "mine.txt")
    with open(txt, "w") as f:
        for _ in range(300):
            f.write("%g %g %g 4\n" % tuple(rng.uniform([0, 0, 4], [100, 100, 96])))
    film = os.path.join(D, "mine.h5")
    run([tool("convert"), txt, "--length-unit", "nm", "--box", "100,100,100", "-o", film])
    p = json_of([tool("porosity"), film, "--region", "all", "--samples", "100000"])
    assert abs(p["porosity"] - np.exp(-300 * 4 / 3 * np.pi * 64 / 1e6)) < 0.01, p
    q = json_of([tool("psd"), film, "--region", "all", "--tolerance", "0.05", "--min-points", "300", "--batch", "150"])
    assert 1e-9 < q["d50"] < 1e-7, q


finish()
