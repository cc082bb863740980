"""The demo workflow at a tiny size: every file exists and opens, and squeezing lowers porosity."""
import json
import os
import subprocess

import h5py

from common import BIN, SOURCE, finish, test, tmpdir

D = tmpdir()


@test
def tiny_demo_runs_and_its_outputs_make_sense():
    subprocess.run(["make", "-s", "-C", os.path.join(SOURCE, "workflows/demo"), f"BIN={os.path.abspath(BIN)}",
                    f"OUT={D}", "PRIMARIES=700", "BOX=3.5e-7,3.5e-7", "STEPS=3000", "WALL_SPEED=-30",
                    "PSD_TOL=0.05"], check=True, stdout=subprocess.DEVNULL)
    for name in ["lib.h5", "film.h5", "squeezed.h5"]:
        with h5py.File(os.path.join(D, name)) as f:
            assert "particles/all/position/value" in f
    with h5py.File(os.path.join(D, "squeezed.h5")) as f:
        assert f["connectivity/sinter_bridges"].shape[0] > 0
        assert f["observables/wall_gap/value"][-1] < f["observables/wall_gap/value"][0]
    p0 = json.load(open(os.path.join(D, "film_porosity.json")))
    p1 = json.load(open(os.path.join(D, "squeezed_porosity.json")))
    assert p1["porosity"] < p0["porosity"], (p0, p1)
    assert os.path.getsize(os.path.join(D, "report.md")) > 200
    assert not [f for f in os.listdir(D) if ".tmp" in f]


finish()
