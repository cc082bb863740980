"""The authors' published scene (examples/authors-31) in its four cases, and agreement with the
authors' own code (LIGGGHTS-NANO, UniHB-IWT, commit c15b1427) when dem-run follows its conventions
(authors.conventions = all). The reference values were measured by running the authors' code on the
same scene: dry, a peak force on the top wall of 16.8 nN (wall at 43.7 nm, step 181,000) and no
bridge broken; wet, a peak of 71.6 nN (wall 45.3 nm, step 174,500) and bridge 15-19 broken in
normal mode at step 176,124."""
import os
import subprocess

import h5py
import numpy as np

from common import BIN, SOURCE, finish, test, tmpdir

D = tmpdir()
DT = 5e-13


def peak_force(case):
    with h5py.File(os.path.join(D, f"{case}_compress.h5")) as f:
        force = f["observables/force_upper/value"][()]
        step = f["observables/force_upper/step"][()]
    k = int(np.argmax(force))
    return force[k], step[k]


def broken_bridges(case):
    """(first id, second id, mode, step) of each broken bridge, ids 1-based as in the csv."""
    with h5py.File(os.path.join(D, f"{case}_compress.h5")) as f:
        pairs = f["connectivity/sinter_bridges"][()]
        state = f["connectivity/sinter_bridge_state"]
        status, time = state["status"][()], state["break_time"][()]
    return [(int(pairs[b][0]) + 1, int(pairs[b][1]) + 1, "normal" if status[b] == 1 else
             "tangential", round(time[b] / DT)) for b in np.nonzero(status)[0]]


@test
def authors_31_primary_scene_runs_in_all_four_cases():
    out = subprocess.run(["make", "-s", "-j2", "-C", os.path.join(SOURCE, "examples/authors-31"),
                          f"BIN={os.path.abspath(BIN)}", f"OUT={D}"], check=True,
                         stdout=subprocess.PIPE, text=True).stdout
    assert out.count("after release") == 4, out
    for v in ["dry", "wet", "authors_dry", "authors_wet"]:
        for stage in ["rest", "compress", "release"]:
            with h5py.File(os.path.join(D, f"{v}_{stage}.h5")) as f:
                assert f["particles/all/position/value"].shape[1] == 31
        with h5py.File(os.path.join(D, f"{v}_compress.h5")) as f:
            assert f["connectivity/sinter_bridges"].shape[0] == 32
        assert peak_force(v)[0] > 1e-9  # nN once the wall reaches the aggregate


@test
def with_the_authors_conventions_the_dry_case_matches_their_code():
    force, step = peak_force("authors_dry")
    assert abs(force - 16.8e-9) <= 0.1 * 16.8e-9, (force, step)
    assert broken_bridges("authors_dry") == []


@test
def with_the_authors_conventions_the_wet_case_matches_their_code():
    force, step = peak_force("authors_wet")
    assert abs(force - 71.6e-9) <= 0.1 * 71.6e-9, (force, step)
    broken = broken_bridges("authors_wet")
    assert len(broken) == 1 and broken[0][:3] == (15, 19, "normal"), broken
    assert abs(broken[0][3] - 176124) <= 2000, broken


@test
def our_physics_resists_the_twist_the_authors_code_loses():
    # The twist defect and the lever arms make the authors' code several times softer here; with
    # our law the same bridge 15-19 fails in normal mode during the compression.
    assert peak_force("dry")[0] > 3 * peak_force("authors_dry")[0]
    assert [b[:3] for b in broken_bridges("dry")] == [(15, 19, "normal")]


finish()
