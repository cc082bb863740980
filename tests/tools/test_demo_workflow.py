"""The demo workflow at a tiny size: every file exists and opens in h5py, porosity falls with the
compaction pressure, the report is written, nothing temporary is left."""
import json
import os
import subprocess

import h5py

from common import BIN, SOURCE, finish, test, tmpdir

D = tmpdir()


@test
def tiny_demo_runs_and_its_outputs_make_sense():
    subprocess.run(["make", "-s", "-j2", "-C", os.path.join(SOURCE, "workflows/demo"),
                    f"BIN={os.path.abspath(BIN)}", f"OUT={D}", "PRIMARIES=400", "BOX=2.5e-7,2.5e-7",
                    "PRESSURES=0.4 3.4", "WALL_SPEED=20", "RELEASE_HEIGHT=5e-9", "STEADY_TIME=2e-9",
                    "POROSITY_TOL=5e-3", "KE_WINDOW=1e-9", "PSD_TOL=0.05", "PSD_MIN=300"],
                   check=True, stdout=subprocess.DEVNULL)
    stages = ["lib", "film", "eq", "compact-0.4", "compact-3.4", "release-0.4", "release-3.4"]
    for name in stages:
        with h5py.File(os.path.join(D, name + ".h5")) as f:
            assert "particles/all/position/value" in f
    with h5py.File(os.path.join(D, "compact-3.4.h5")) as f:
        assert f["connectivity/sinter_bridges"].shape[0] > 0
        assert f["observables/pressure_upper/value"][-1] >= 3.4e6
    phi = {s: json.load(open(os.path.join(D, s + "_porosity.json")))["porosity"]
           for s in ["film", "release-0.4", "release-3.4"]}
    assert phi["release-3.4"] < phi["release-0.4"] < phi["film"], phi
    for s in ["release-0.4", "release-3.4"]:
        assert "d50" in json.load(open(os.path.join(D, s + "_psd.json")))
        assert "bridges_initial" in json.load(open(os.path.join(D, s + "_fragments.json")))
    with open(os.path.join(D, "report.md")) as f:
        report = f.read()
    # The paper's values beside the run's, for the pressures the paper reports.
    assert "Beside the paper" in report, report
    for row in ["| 0.4 MPa | porosity (bulk) | 0.83 |", "| 3.4 MPa | porosity (bulk) | 0.76 |",
                "| 3.4 MPa | bridges broken | about 1.5% |"]:
        assert row in report, row
    assert not [f for f in os.listdir(D) if ".tmp" in f or "checkpoint" in f]


finish()
