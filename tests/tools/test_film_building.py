"""gen-aggregates and deposit from the command line: determinism over threads, reports, bad input."""
import os

import h5py
import numpy as np

from common import finish, run, same_h5, test, tmpdir, tool

D = tmpdir()


@test
def same_seed_same_files_whatever_the_thread_count():
    for threads in ("1", "2"):
        run([tool("gen-aggregates"), "--primaries", "3000", "--seed", "9", "--threads", threads,
             "-q", "-o", os.path.join(D, f"lib{threads}.h5")])
        run([tool("deposit"), os.path.join(D, f"lib{threads}.h5"), "--primaries", "3000", "--box",
             "3e-7,3e-7", "--seed", "4", "--threads", threads, "-q", "-o", os.path.join(D, f"film{threads}.h5")])
    assert same_h5(os.path.join(D, "lib1.h5"), os.path.join(D, "lib2.h5")) == []
    assert same_h5(os.path.join(D, "film1.h5"), os.path.join(D, "film2.h5")) == []
    run([tool("gen-aggregates"), "--primaries", "3000", "--seed", "10", "-q", "-o", os.path.join(D, "lib3.h5")])
    assert same_h5(os.path.join(D, "lib1.h5"), os.path.join(D, "lib3.h5")) != []


@test
def summaries_report_the_fit_height_and_porosity():
    _, err = run([tool("gen-aggregates"), "--aggregates", "200", "--df", "2.0", "--kf", "1.2",
                  "-o", os.path.join(D, "lib_s.h5")])
    assert "D_f = 2" in err and "k_f = 1.2" in err, err
    _, err = run([tool("deposit"), os.path.join(D, "lib_s.h5"), "--aggregates", "200", "--box",
                  "5e-7,5e-7", "-o", os.path.join(D, "film_s.h5")])
    assert "film height" in err and "porosity" in err, err
    with h5py.File(os.path.join(D, "film_s.h5")) as f:
        z = f["particles/all/position/value"][-1][:, 2]
        r = f["particles/all/radius"][:]
        assert np.isclose(f["particles/all/box/edges"][2], (z + r).max())
        assert (z - r).min() > -1e-15
        assert len(np.unique(f["particles/all/aggregate"][:])) == 200


@test
def on_the_fly_generation_matches_a_library_of_the_same_seed():
    # Without a library, deposit builds aggregate k exactly as gen-aggregates would.
    run([tool("deposit"), "--aggregates", "30", "--box", "4e-7,4e-7", "--seed", "3", "-q",
         "-o", os.path.join(D, "fly.h5")])
    with h5py.File(os.path.join(D, "fly.h5")) as f:
        n_fly = np.bincount(f["particles/all/aggregate"][:])
    run([tool("gen-aggregates"), "--aggregates", "30", "--seed", "3", "-q", "-o", os.path.join(D, "lib30.h5")])
    with h5py.File(os.path.join(D, "lib30.h5")) as f:
        n_lib = np.bincount(f["particles/all/aggregate"][:])
    assert list(n_fly) == list(n_lib)


@test
def bad_parameters_exit_2_with_a_clear_message():
    out = os.path.join(D, "bad.h5")
    for args, text in [(["--aggregates", "3", "--df", "3.5"], "--df"),
                       (["--aggregates", "3", "--df", "1.0"], "--df"),
                       (["--aggregates", "3", "--size", "1"], "--size"),
                       (["--aggregates", "3", "--dp-min", "25"], "--dp-min"),
                       (["--aggregates", "3", "--n-min", "50", "--n-max", "20"], "--n-min"),
                       (["--aggregates", "3", "--primaries", "10"], "exactly one"),
                       ([], "exactly one")]:
        _, err = run([tool("gen-aggregates")] + args + ["-o", out], expect=2)
        assert text in err, (args, err)
        assert not os.path.exists(out)
    _, err = run([tool("deposit"), os.path.join(D, "lib_s.h5"), "--box", "3e-8,3e-8", "-o", out], expect=2)
    assert "smaller than an aggregate" in err, err
    _, err = run([tool("deposit"), os.path.join(D, "lib_s.h5"), "--box", "-1,2", "-o", out], expect=2)
    assert "--box" in err
    _, err = run([tool("deposit"), os.path.join(D, "missing.h5"), "-o", out], expect=1)
    assert "missing.h5" in err
    assert not os.path.exists(out)


finish()
