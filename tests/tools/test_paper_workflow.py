"""The paper workflow at a tiny size: four variants, two pressures, every output opens, every
figure is written, and the published ordering holds (rigid aggregates keep the most porosity,
compaction lowers the porosity of the variants that can rearrange)."""
import json
import os
import re
import subprocess

import h5py

from common import BIN, SOURCE, finish, test, tmpdir

D = tmpdir()
PRESSURES = ["0.4", "3.4"]  # the experiment's pressures: the report's statement rows need them
VARIANTS = ["elastic15", "elastic4.2", "rigid", "single"]


@test
def tiny_paper_study_runs_and_shows_the_published_ordering():
    subprocess.run(["make", "-s", "-j2", "-C", os.path.join(SOURCE, "workflows/paper"),
                    f"BIN={os.path.abspath(BIN)}", f"OUT={D}", "PRIMARIES=400", "BOX=2.5e-7,2.5e-7",
                    "PRESSURES=" + " ".join(PRESSURES), "WALL_SPEED=20", "RELEASE_HEIGHT=5e-9",
                    "STEADY_TIME=2e-9", "POROSITY_TOL=5e-3", "KE_WINDOW=1e-9", "EQ_MAX_TIME=2e-8",
                    "PSD_TOL=0.05", "REGION=all"], check=True, stdout=subprocess.DEVNULL)
    phi = {}
    for v in VARIANTS:
        for p in PRESSURES:
            with h5py.File(os.path.join(D, f"release_{v}_{p}.h5")) as f:
                assert f["observables/pressure_upper/value"][()].max() >= float(p) * 1e6
            with h5py.File(os.path.join(D, f"release_{v}_{p}_psd.h5")) as f:
                assert f["results/Q2"].shape[0] > 10
            phi[v, p] = json.load(open(os.path.join(D, f"release_{v}_{p}_porosity.json")))["porosity"]
    for v in ["elastic15", "elastic4.2", "single"]:
        assert phi[v, "3.4"] < phi[v, "0.4"], (v, phi)
    for p in PRESSURES:
        assert phi["rigid", p] > max(phi[v, p] for v in ["elastic15", "elastic4.2", "single"]), phi
    report = open(os.path.join(D, "report.md")).read()
    for fig in ["fig1_film", "fig2_compaction", "fig3_porosity", "fig4_psd", "fig5_broken",
                "fig6_broken_positions", "fig7_aggregates"]:
        assert fig + ".png" in report and os.path.getsize(os.path.join(D, fig + ".png")) > 5000, fig
    # One row per statement of the paper's results, each with a verdict, and a cause for a "no".
    rows = [ln for ln in report[report.index("The paper's statements"):].splitlines()
            if ln.startswith("| 3.") or ln.startswith("| 4 |")]
    assert len(rows) >= 18, rows
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        assert cells[3] in ("yes", "no") and (cells[3] == "yes") == (cells[4] == ""), cells
    assert any("rigid aggregates largely overestimate" in ln for ln in rows), rows
    assert not [f for f in os.listdir(D) if ".tmp" in f or "checkpoint" in f]


@test
def a_released_film_without_a_bulk_is_analysed_whole_and_marked():
    # 400 primaries on 250 x 250 nm compact to a few primaries' thickness: no film has a bulk.
    for v in VARIANTS:
        for p in PRESSURES:
            for suffix in ["_porosity.json", "_psd.h5"]:
                os.remove(os.path.join(D, f"release_{v}_{p}{suffix}"))
    os.remove(os.path.join(D, "report.md"))
    run = subprocess.run(["make", "-s", "-j2", "-C", os.path.join(SOURCE, "workflows/paper"),
                          f"BIN={os.path.abspath(BIN)}", f"OUT={D}", "PRIMARIES=400",
                          "BOX=2.5e-7,2.5e-7", "PRESSURES=" + " ".join(PRESSURES),
                          "PSD_TOL=0.05", "REGION=bulk"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "no bulk region, analysed whole" in run.stderr, run.stderr
    for v in VARIANTS:
        for p in PRESSURES:
            j = json.load(open(os.path.join(D, f"release_{v}_{p}_porosity.json")))
            assert j["region"] == "all", (v, p, j)
            with h5py.File(os.path.join(D, f"release_{v}_{p}_psd.h5")) as f:
                assert f["results/Q2"].shape[0] > 10
    report = open(os.path.join(D, "report.md")).read()
    assert "Analysed as the whole film, having no bulk region" in report, report[:2000]
    assert "(some films analysed whole, see above)" in report, report[:4000]
    left = [f for f in os.listdir(D) if f.endswith(".tmp") or f.endswith(".err")]
    assert not left, left


@test
def the_report_states_the_measured_wall_speed_correction_beside_its_rows():
    # A wall-speed study's summary (workflows/wall-speed/summary.py --json) in which this run's
    # 20 m/s raised the 15 GPa porosity after 0.4 MPa by 0.050 ± 0.001 over the paper's 0.5 m/s
    # (beyond its error: the report gives ours minus 0.050 with its verdict) and the one after
    # 3.4 MPa by 0.001 ± 0.004 (within its error: the correction alone).
    study = {"reference": "0.5", "film": "37500_250", "seeds": ["1", "2", "3"], "source": "test",
             "speeds": {"0.5": {}, "20": {"15": {
                 "0.4": {"porosity_all": {"n": 3, "mean": 0.9, "sd": 0.001, "delta": 0.05, "se": 0.001}},
                 "3.4": {"porosity_all": {"n": 3, "mean": 0.8, "sd": 0.004, "delta": 0.001, "se": 0.004}}}}}}
    path = os.path.join(D, "study.json")
    json.dump(study, open(path, "w"))
    os.remove(os.path.join(D, "report.md"))
    subprocess.run(["make", "-s", "-C", os.path.join(SOURCE, "workflows/paper"),
                    f"BIN={os.path.abspath(BIN)}", f"OUT={D}", "PRIMARIES=400", "BOX=2.5e-7,2.5e-7",
                    "PRESSURES=" + " ".join(PRESSURES), "WALL_SPEED=20", "PSD_TOL=0.05",
                    "REGION=bulk", f"WALL_CORRECTIONS={path}"], check=True, stdout=subprocess.DEVNULL)
    report = open(os.path.join(D, "report.md")).read()
    phi = json.load(open(os.path.join(D, "release_elastic15_0.4_porosity.json")))["porosity"]
    rows = {ln.split("|")[1].strip(): [c.strip() for c in ln.strip("|").split("|")]
            for ln in report.splitlines() if ln.startswith("| porosity after")}
    low = rows["porosity after 0.4 MPa, elastic bridges, 15 GPa"]
    verdict = "yes" if abs(phi - 0.05 - 0.83) <= 0.02 else "no"
    assert low[5] == f"{phi - 0.05:.3f} (-0.050 ± 0.001): {verdict}", low
    assert rows["porosity after 3.4 MPa, elastic bridges, 15 GPa"][5] == \
        "-0.001 ± 0.004, within its error", rows
    assert rows["porosity after 0.4 MPa, rigid aggregates"][5] == "not measured", rows
    assert "at the paper's 0.5 m/s instead of 20 m/s" in report, report[:3000]


@test
def each_scale_deposits_the_film_the_docs_name():
    # Areal density (primaries per square micrometre), box width and analysed region of each SCALE,
    # as the Makefile's header and docs/accuracy.md's film-size tables name them.
    named = {"quick": (12_500, 400e-9, "all"), "small": (37_500, 250e-9, "bulk"),
             "medium": (37_500, 400e-9, "bulk"), "default": (75_000, 400e-9, "bulk"),
             "paper-density": (150_000, 400e-9, "bulk")}
    for scale, (density, width, region) in named.items():
        plan = subprocess.run(["make", "-n", "-C", os.path.join(SOURCE, "workflows/paper"),
                               f"SCALE={scale}", f"OUT={tmpdir()}", "BIN=/nonexistent"],
                              capture_output=True, text=True, check=True).stdout
        m = re.search(r"deposit --primaries (\d+) --box ([0-9.e+-]+),([0-9.e+-]+) ", plan)
        assert m, (scale, plan[:500])
        n, x, y = int(m[1]), float(m[2]), float(m[3])
        assert abs(x - width) < 1e-12 and x == y, (scale, x, y)
        assert abs(n / (x * y * 1e12) - density) <= 0.001 * density, (scale, n, x)
        assert f"--region {region} " in plan, (scale, region)
        assert region == "bulk" or "--region bulk" not in plan, scale
    bad = subprocess.run(["make", "-n", "-C", os.path.join(SOURCE, "workflows/paper"), "SCALE=huge"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "SCALE=huge" in bad.stderr, bad.stderr


finish()
