"""The authors' published scene (examples/authors-31) runs end to end: 32 bridges are created in the
31-primary aggregate, the walls squeeze it (the force on the upper wall rises), and every stage's
film reads back."""
import os
import subprocess

import h5py

from common import BIN, SOURCE, finish, test, tmpdir

D = tmpdir()


@test
def authors_31_primary_scene_runs_dry_and_wet():
    out = subprocess.run(["make", "-s", "-C", os.path.join(SOURCE, "examples/authors-31"),
                          f"BIN={os.path.abspath(BIN)}", f"OUT={D}"], check=True,
                         stdout=subprocess.PIPE, text=True).stdout
    assert "after release" in out, out
    for v in ["dry", "wet"]:
        for stage in ["rest", "compress", "release"]:
            with h5py.File(os.path.join(D, f"{v}_{stage}.h5")) as f:
                assert f["particles/all/position/value"].shape[1] == 31
        with h5py.File(os.path.join(D, f"{v}_compress.h5")) as f:
            assert f["connectivity/sinter_bridges"].shape[0] == 32
            force = f["observables/force_upper/value"][()]
            assert force.max() > 1e-9, force.max()  # nN once the wall reaches the aggregate


finish()
