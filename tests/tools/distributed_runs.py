"""dem-run on several MPI ranks against one process (built with -DFILMDEM_MPI=ON; CTest label mpi).

Every owned primary's force is summed in the same order as in one process, and the observables are
summed in film order on rank 0, so the elastic and the single-primary variants give the same bits
on 2, 3, 4 and 8 ranks, in every dataset, and a state written on some ranks (a checkpoint too)
continues on others. The rigid variant sums body loads over ranks: its trajectory agrees
to 1e-9 relative over 3000 steps (measured: 3e-16 in positions, 1e-13 in angular velocities)."""
import os
import re
import shutil
import subprocess

import h5py
import numpy as np

from common import finish, run, same_h5, test, tmpdir, tool, write_film_h5py

MPIEXEC = os.environ.get("FILMDEM_MPIEXEC", "mpirun")
ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "OMP_NUM_THREADS": "1"}
os.environ.update(ENV)
D = tmpdir()
FILM = os.path.join(D, "film.h5")
run([tool("gen-aggregates"), "--primaries", "1500", "--seed", "3", "-q", "-o", D + "/agg.h5"])
run([tool("deposit"), D + "/agg.h5", "--primaries", "1500", "--box", "2.5e-7,2.5e-7", "--seed", "3",
     "-q", "-o", FILM])
COMPACT = ["compact", "--target-pressure", "2e6", "--wall-speed", "100", "--observe-every", "200"]
# The same film drifting at 60 m/s in x and 150 m/s in y (Galilean: the same physics), so that
# every primary crosses rank boundaries.
MOVING = os.path.join(D, "moving.h5")
shutil.copy(FILM, MOVING)
with h5py.File(MOVING, "a") as f:
    g = f.create_group("particles/all/velocity")
    g.create_dataset("step", data=np.array([0]))
    g.create_dataset("time", data=np.array([0.0])).attrs["unit"] = "s"
    v = np.tile([60.0, 150.0, 0.0], (f["particles/all/position/value"].shape[1], 1))[None, ...]
    g.create_dataset("value", data=v).attrs["unit"] = "m s-1"


def dem(args, ranks=None, expect=0):
    cmd = [tool("dem-run")] + args
    if ranks:
        cmd = [MPIEXEC, "--oversubscribe", "-np", str(ranks)] + cmd
    return run(cmd, expect=expect)[1]


def failing_dem(args, ranks=2):
    """Runs dem-run on several ranks, expecting it to fail: returns its stderr."""
    p = subprocess.run([MPIEXEC, "--oversubscribe", "-np", str(ranks), tool("dem-run")] + args,
                       capture_output=True, timeout=60)
    err = p.stderr.decode(errors="replace")
    assert p.returncode != 0, err
    return err


def report_numbers(err):
    m = re.search(r"(\S+) pairs and (\S+) bridges across ranks, (\S+) migrations", err)
    assert m, err
    r = re.search(r"(\S+) rebalances", err)
    return float(m.group(1)), float(m.group(2)), float(m.group(3)), float(r.group(1))


def compare(a, b, rel_observables=0.0, rel_state=0.0):
    """Datasets outside /observables must be equal (or within rel_state); observables to round-off."""
    diffs = [d for d in same_h5(a, b, skip=("/parameters", "/observables"))]
    with h5py.File(a) as fa, h5py.File(b) as fb:
        for name in fa["observables"]:
            for part in ("step", "time", "value"):
                x, y = fa[f"observables/{name}/{part}"][()], fb[f"observables/{name}/{part}"][()]
                assert x.shape == y.shape, f"{name}/{part}: {x.shape} vs {y.shape}"
                scale = max(np.abs(x).max(), 1e-300)
                assert np.abs(x - y).max() <= rel_observables * scale, f"observables/{name}/{part}"
        if rel_state > 0:
            keep = []
            for d in diffs:
                path = d.split()[0]
                if path in fa and isinstance(fa[path], h5py.Dataset) and fa[path].shape == fb[path].shape:
                    x, y = fa[path][()].astype(float), fb[path][()].astype(float)
                    if np.abs(x - y).max() <= rel_state * max(np.abs(x).max(), 1e-300):
                        continue
                keep.append(d)
            diffs = keep
    assert not diffs, diffs[:5]


@test
def elastic_compaction_on_two_ranks_matches_one_process():
    one, two = D + "/c1.h5", D + "/c2.h5"
    dem(COMPACT + [FILM, "-o", one])
    err = dem(COMPACT + [FILM, "-o", two], ranks=2)
    compare(one, two)
    pairs, bridges, migrations, _ = report_numbers(err)
    assert pairs > 0 and bridges > 0, err
    # Bridges across the periodic seam as well as across the rank boundary.
    with h5py.File(FILM) as f:
        x = f["particles/all/position/value"][0]
        L = f["particles/all/box/edges"][()]
    with h5py.File(one) as f:
        b = f["connectivity/sinter_bridges"][()]
        steps = f["observables/pressure_upper/step"][()]
    d = np.abs(x[b[:, 0]] - x[b[:, 1]])
    assert ((d[:, 0] > L[0] / 2) | (d[:, 1] > L[1] / 2)).sum() > 0
    assert steps[-1] > 1000  # the stop criterion (target pressure) ended it on both at this step


@test
def single_primaries_on_two_ranks_match_one_process():
    one, two = D + "/s1.h5", D + "/s2.h5"
    dem(COMPACT + ["--bridges.model", "none", FILM, "-o", one])
    dem(COMPACT + ["--bridges.model", "none", FILM, "-o", two], ranks=2)
    compare(one, two)


@test
def rigid_aggregates_on_two_ranks_match_one_process_to_round_off():
    one, two = D + "/r1.h5", D + "/r2.h5"
    args = ["run", "--steps", "3000", "--bridges.model", "rigid", FILM]
    dem(args + ["-o", one])
    dem(args + ["-o", two], ranks=2)
    compare(one, two, rel_observables=1e-9, rel_state=1e-9)


@test
def migration_many_times_loses_nothing():
    # The drifting film: every primary crosses rank boundaries several times in 6000 steps;
    # columns re-cut at every build.
    with h5py.File(MOVING) as f:
        n = f["particles/all/position/value"].shape[1]
    one, two = D + "/m1.h5", D + "/m2.h5"
    args = ["run", "--steps", "6000", MOVING]
    dem(args + ["-o", one])
    err = dem(args + ["-o", two, "--rebalance-threshold", "1.0"], ranks=2)
    compare(one, two)
    _, _, migrations, rebalances = report_numbers(err)
    assert migrations > 3 * n and rebalances > 10, err
    # Re-cut by feedback on measured time instead: other cuts, the same bits.
    timed = D + "/m2t.h5"
    err = dem(args + ["-o", timed, "--rebalance-by", "time", "--rebalance-threshold", "1.0"], ranks=2)
    compare(one, timed)
    with h5py.File(one) as a, h5py.File(two) as b:
        assert a["particles/all/radius"].shape == (n,) and b["particles/all/radius"].shape == (n,)
        st = b["connectivity/sinter_bridge_state/status"][()]
        assert (st == 0).all() and len(st) > n / 2  # every bridge still there and intact
        assert len(b["filmdem/contact_history"]) > 0


# Weak bridges (sigma_B = tau_B = 0.3 GPa) in the drifting film, compacted: a third of them break.
WEAK = COMPACT + ["--bridges.sigma", "3e8", "--bridges.tau", "3e8", MOVING]
_weak_reference = []


def weak_bridges_in_one_process():
    if not _weak_reference:
        _weak_reference.append(D + "/b1.h5")
        dem(WEAK + ["-o", _weak_reference[0]])
    return _weak_reference[0]


@test
def bridges_breaking_while_migrating_match_one_process():
    # Many of the breaking bridges cross the rank boundary while every primary migrates about
    # twice. A broken bridge must stop adding force on both of its primaries' ranks.
    two = D + "/b2.h5"
    err = dem(WEAK + ["-o", two, "--rebalance-threshold", "1.0"], ranks=2)
    compare(weak_bridges_in_one_process(), two)
    _, _, migrations, _ = report_numbers(err)
    with h5py.File(two) as f:
        st = f["connectivity/sinter_bridge_state/status"][()]
        n = f["particles/all/radius"].shape[0]
    assert (st != 0).sum() > 100 and migrations > n, (int((st != 0).sum()), migrations)


@test
def four_ranks_in_two_by_two_columns_match_one_process():
    # Cuts in x and in y, corners where four columns meet, each rank a neighbour of another across
    # a cut and across the periodic seam: the weak bridges case, re-cut at every build, on 4 ranks
    # (oversubscribed on a small machine) against one process.
    four = D + "/b4.h5"
    err = dem(WEAK + ["-o", four, "--rebalance-threshold", "1.0"], ranks=4)
    assert "(2 x 2 columns" in err, err
    compare(weak_bridges_in_one_process(), four)
    pairs, bridges, migrations, rebalances = report_numbers(err)
    with h5py.File(four) as f:
        n = f["particles/all/radius"].shape[0]
    assert pairs > 0 and bridges > 0 and migrations > 2 * n and rebalances > 100, err


@test
def three_and_eight_ranks_match_one_process():
    # Column counts that are not powers of two (1 x 3) and eight ranks (2 x 4, oversubscribed):
    # the weak bridges case, re-cut at every build, against one process.
    for ranks, layout in ((3, "(1 x 3 columns"), (8, "(2 x 4 columns")):
        out = D + f"/b{ranks}.h5"
        err = dem(WEAK + ["-o", out, "--rebalance-threshold", "1.0"], ranks=ranks)
        assert layout in err, (ranks, err)
        compare(weak_bridges_in_one_process(), out)


@test
def state_written_on_some_ranks_continues_on_others():
    whole, half2, half1 = D + "/w.h5", D + "/h2.h5", D + "/h1.h5"
    args = ["run", "--steps", "3000", FILM, "-o", whole]
    dem(args)
    dem(["run", "--steps", "1500", FILM, "-o", half2], ranks=2)
    dem(["run", "--steps", "1500", FILM, "-o", half1])
    on1, on2 = D + "/on1.h5", D + "/on2.h5"
    dem(["run", "--steps", "1500", half2, "-o", on1])
    dem(["run", "--steps", "1500", half1, "-o", on2], ranks=2)
    # And from 3 ranks to 8 (columns 1 x 3, then 2 x 4: every primary changes rank).
    half3, on8 = D + "/h3.h5", D + "/on8.h5"
    dem(["run", "--steps", "1500", FILM, "-o", half3], ranks=3)
    dem(["run", "--steps", "1500", half3, "-o", on8], ranks=8)
    for out in (on1, on2, on8):
        # (the observables rows follow each stage's own schedule; stage_state records where the
        # second stage began)
        diffs = same_h5(whole, out, skip=("/parameters", "/observables", "/filmdem/stage_state"))
        assert not diffs, (out, diffs[:5])


def interrupted_then_continued(ranks, continued_on):
    """SIGTERM to a run on `ranks` ranks: it checkpoints; the checkpoint continued on
    `continued_on` ranks (None: one process) equals one process run straight to the same step."""
    import signal
    import subprocess
    import time
    tag = f"{ranks}_{continued_on}"
    out, ck = D + f"/int{tag}.h5", D + f"/int{tag}.ck.h5"
    args = ["run", "--steps", "400000", FILM, "-o", out, "--checkpoint", ck,
            "--checkpoint-every", "2000"]
    p = subprocess.Popen([MPIEXEC, "--oversubscribe", "-np", str(ranks), tool("dem-run")] + args,
                         stderr=subprocess.PIPE)
    # The first scheduled checkpoint shows the stage is running (a slow build takes a while to set
    # up); then the signal.
    for _ in range(1200):
        if os.path.exists(ck):
            break
        time.sleep(0.1)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=60)[1].decode(errors="replace")
    # (mpirun, signalled itself, reports its own status, not the ranks' 128 + 15)
    assert p.returncode != 0 and "stopped by signal 15" in err, (p.returncode, err)
    assert os.path.exists(ck) and not os.path.exists(out), err
    with h5py.File(ck) as f:
        at = int(f["particles/all/position/step"][-1])
    assert 0 < at < 400000
    resumed, straight = D + f"/res{tag}.h5", D + f"/straight{tag}.h5"
    dem(["run", "--steps", "500", ck, "-o", resumed], ranks=continued_on)
    dem(["run", "--steps", str(at + 500), FILM, "-o", straight])
    diffs = same_h5(straight, resumed, skip=("/parameters", "/observables", "/filmdem/stage_state"))
    assert not diffs, diffs[:5]


@test
def interrupted_on_two_ranks_resumes_on_one():
    interrupted_then_continued(2, None)


@test
def interrupted_on_three_ranks_resumes_on_eight():
    interrupted_then_continued(3, 8)


@test
def bridge_longer_than_the_ghost_layer_fails_cleanly():
    # A row of 3 nm primaries along y (the 2 ranks cut the box in y) with one bridge of rest
    # length 1 nm between primaries 100 nm apart, one in each column: the ghost layer (about 9 nm)
    # cannot hold its partner. One process runs it (the bridge breaks at once); 2 ranks refuse at
    # the first build, naming both primaries, and write nothing.
    film, out = D + "/long_bridge.h5", D + "/long_bridge_out.h5"
    pos = [[100e-9, 5e-9 + 10e-9 * k, 20e-9] for k in range(20)]
    write_film_h5py(film, pos, [3e-9] * 20, aggregate=[0] * 20, edges=(200e-9, 200e-9, 100e-9),
                    bridges=[(4, 14)])
    dem(["run", "--steps", "10", film, "-o", D + "/long_bridge_one.h5"])
    err = failing_dem(["run", "--steps", "10", film, "-o", out])
    assert "the bridge between particles 4 and 14 is longer than the ghost layer" in err, err
    assert not os.path.exists(out), err


@test
def bridge_beyond_the_pair_range_matches_one_process():
    # Between builds only the ghosts that the lists read are sent. A bridge can reach further than
    # any listed pair: here 3 nm primaries 10 nm apart along y (no pair within range) and one
    # bridge of rest length 15 nm between primaries 20 nm apart on either side of the cut, which
    # pulls them together. Its partner is a ghost outside every pair row: if it were not sent
    # every step the bridge would pull on its build-time position and the results would differ.
    film = D + "/far_bridge.h5"
    pos = [[100e-9, 5e-9 + 10e-9 * k, 20e-9] for k in range(20)]
    write_film_h5py(film, pos, [3e-9] * 20, aggregate=[0] * 20, edges=(200e-9, 200e-9, 100e-9),
                    bridges=[(8, 10)])
    with h5py.File(film, "r+") as f:
        f["connectivity/sinter_bridge_state/rest_length"][...] = 15e-9
    args = ["run", "--steps", "3000", "--observe-every", "100", "--bridges.breakable", "0", film]
    one, two = D + "/far_bridge_one.h5", D + "/far_bridge_two.h5"
    dem(args + ["-o", one])
    err = dem(args + ["-o", two], ranks=2)
    _, bridges, _, _ = report_numbers(err)
    assert bridges == 1, err  # the bridge crosses the cut
    with h5py.File(one) as f:
        x = f["particles/all/position/value"][-1]
    assert abs(x[10, 1] - x[8, 1]) < 19.5e-9  # the bridge did pull
    compare(one, two)


@test
def a_film_piped_to_rank_0_runs_as_from_a_file():
    # Rank 0 reads stdin, parses it and hands the others their shares, as it does a file.
    one, piped = D + "/p1.h5", D + "/p3.h5"
    dem(["run", "--steps", "300", "--observe-every", "100", FILM, "-o", one])
    with open(FILM, "rb") as f:
        p = subprocess.run([MPIEXEC, "--oversubscribe", "-np", "3", tool("dem-run"), "run",
                            "--steps", "300", "--observe-every", "100", "-", "-o", piped],
                           stdin=f, capture_output=True, timeout=120)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    compare(one, piped)


@test
def missing_input_fails_cleanly_on_every_rank():
    err = failing_dem(["run", "--steps", "10", D + "/nothing.h5", "-o", D + "/never.h5"])
    assert "nothing.h5" in err and not os.path.exists(D + "/never.h5"), err


finish()
