"""The demo workflow at a tiny size: every file exists and opens in h5py, porosity falls with the
compaction pressure, the report is written, nothing temporary is left."""
import json
import os
import subprocess
import sys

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


@test
def the_report_states_what_the_paper_wall_speed_changes():
    # A wall-speed study (workflows/wall-speed/summary.py --json) in which 20 m/s raised the 4.2
    # GPa bulk porosity after 0.4 MPa by 0.050 ± 0.001 over 0.5 m/s: the demo's row gives the
    # change at the paper's speed, -0.050, beyond its error; a row the study lacks says so.
    study = {"reference": "0.5", "film": "37500_250", "seeds": ["1", "2"], "source": "test",
             "speeds": {"0.5": {}, "20": {"4.2": {"0.4": {"porosity_bulk": {
                 "n": 2, "mean": 0.9, "sd": 0.001, "delta": 0.05, "se": 0.001}}}}}}
    path = os.path.join(D, "study.json")
    json.dump(study, open(path, "w"))
    report = subprocess.run([sys.executable, os.path.join(SOURCE, "workflows/demo/summarize.py"), D,
                             "0.4 3.4", "wall 20 m/s", "20", path], check=True,
                            capture_output=True, text=True).stdout
    rows = [ln for ln in report.splitlines() if ln.startswith("| 0.4 MPa | porosity (bulk)")]
    assert rows and rows[0].endswith("| -0.050 ± 0.001 (beyond its error) |"), rows
    assert "| 3.4 MPa | bridges broken | about 1.5% |" in report and "not measured |" in report
    assert "the change at the paper's 0.5 m/s" in report, report[:2000]


finish()
