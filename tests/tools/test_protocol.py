"""dem-run protocol stages from the command line: a piped chain, independent targets, signals and
--resume (bitwise equal to an uninterrupted run), kill -9 safety, rejected checkpoints."""
import os
import signal
import subprocess
import time

import h5py

from common import finish, run, same_h5, test, tmpdir, tool

D = tmpdir()
FILM = os.path.join(D, "film.h5")
run([tool("deposit"), "--primaries", "300", "--box", "1e-7,1e-7", "--n-median", "16", "--size", "16",
     "--dp-min", "8", "--dp-max", "12", "--seed", "5", "-q", "-o", FILM])
FAST = ["--ke-window", "1e-9", "--wall-speed", "10", "--release-height", "5e-9",
        "--steady-time", "1e-9", "--porosity-tolerance", "5e-3", "--observe-every", "200", "-q"]


def series(path, name):
    with h5py.File(path, "r") as f:
        return f[f"observables/{name}/value"][()], f[f"observables/{name}/step"][()]


@test
def stages_chain_through_pipes_and_record_their_observables():
    eq = os.path.join(D, "eq.h5")
    out = os.path.join(D, "released.h5")
    p1 = subprocess.Popen([tool("dem-run"), "equilibrate", FILM, "-o", "-"] + FAST,
                          stdout=subprocess.PIPE)
    p2 = subprocess.Popen([tool("dem-run"), "compact", "-", "--target-pressure", "5e5", "-o", "-"]
                          + FAST, stdin=p1.stdout, stdout=subprocess.PIPE)
    p1.stdout.close()
    run([tool("dem-run"), "release", "-", "-o", out] + FAST, stdin=p2.stdout)
    assert p1.wait() == 0 and p2.wait() == 0
    pressure, _ = series(out, "pressure_upper")
    assert pressure.max() >= 5e5, pressure.max()
    with h5py.File(out, "r") as f:
        chain = [f[f"parameters/provenance/{k}"].attrs["tool"] for k in sorted(f["parameters/provenance"])]
        names = set(f["observables"])
    assert chain[-3:] == ["dem-run"] * 3, chain
    for name in ["kinetic_energy", "wall_gap", "film_height", "pressure_lower", "pressure_upper",
                 "porosity_walls", "porosity_film", "coordination", "bridges_intact",
                 "bridges_broken_normal", "bridges_broken_tangential"]:
        assert name in names, name
    # A stage reading a file gives the same film as the pipe did.
    run([tool("dem-run"), "equilibrate", FILM, "-o", eq] + FAST)
    eq_pipe = os.path.join(D, "eq_pipe.h5")
    with open(eq_pipe, "wb") as fh:
        fh.write(run([tool("dem-run"), "equilibrate", FILM, "-o", "-"] + FAST)[0])
    assert not same_h5(eq, eq_pipe), same_h5(eq, eq_pipe)


@test
def several_targets_branch_from_one_descent_and_equal_lone_runs():
    eq = os.path.join(D, "eq.h5")
    pattern = os.path.join(D, "c{p}.h5")
    run([tool("dem-run"), "compact", eq, "--target-pressure", "6e5,2e5", "--table",
                  os.path.join(D, "c{p}.tsv"), "-o", pattern] + FAST)
    for p, name in [("2e5", "c0.2.h5"), ("6e5", "c0.6.h5")]:
        one = os.path.join(D, f"single{p}.h5")
        run([tool("dem-run"), "compact", eq, "--target-pressure", p, "-o", one] + FAST)
        # The branch equals a lone run to its target, bit for bit (provenance aside).
        diffs = same_h5(one, os.path.join(D, name))
        assert not diffs, diffs[:5]
    assert os.path.exists(os.path.join(D, "c0.2.tsv")) and os.path.exists(os.path.join(D, "c0.6.tsv"))
    _, steps_low = series(os.path.join(D, "c0.2.h5"), "pressure_upper")
    _, steps_high = series(os.path.join(D, "c0.6.h5"), "pressure_upper")
    assert steps_low[-1] < steps_high[-1]
    _, err = run([tool("dem-run"), "compact", eq, "--target-pressure", "2e5,6e5", "-o",
                  os.path.join(D, "x.h5")], expect=2)
    assert "{p}" in err, err


@test
def a_descent_to_several_targets_resumes_after_its_first_branch():
    eq = os.path.join(D, "eq.h5")
    pattern = os.path.join(D, "r{p}.h5")
    args = [tool("dem-run"), "compact", eq, "--target-pressure", "2e5,6e5", "--checkpoint-every",
            "200", "-o", pattern] + FAST
    ck = os.path.join(D, "r0.6.h5.checkpoint.h5")
    p = subprocess.Popen(args, stderr=subprocess.PIPE)
    while not os.path.exists(os.path.join(D, "r0.2.h5")) and p.poll() is None:
        time.sleep(0.02)
    while not os.path.exists(ck) and p.poll() is None:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    p.communicate()
    assert p.returncode == 128 + signal.SIGTERM and os.path.exists(ck)
    run(args + ["--resume", ck])
    for name in ["0.2", "0.6"]:
        diffs = same_h5(os.path.join(D, f"c{name}.h5"), os.path.join(D, f"r{name}.h5"))
        assert not diffs, diffs[:5]


def compact_command(out, extra=(), every="1000"):
    eq = os.path.join(D, "eq.h5")
    return [tool("dem-run"), "compact", eq, "--target-pressure", "8e5", "--checkpoint-every", every,
            "-o", out] + FAST + list(extra)


@test
def sigterm_checkpoint_and_resume_give_the_uninterrupted_result_bitwise():
    ref = os.path.join(D, "ref.h5")
    run(compact_command(ref, ["--threads", "1"]))
    out = os.path.join(D, "interrupted.h5")
    ck = out + ".checkpoint.h5"
    p = subprocess.Popen(compact_command(out, ["--threads", "2"]), stderr=subprocess.PIPE)
    while not os.path.exists(ck) and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate()
    assert p.returncode == 128 + signal.SIGTERM, (p.returncode, err)
    assert b"--resume" in err, err
    assert not os.path.exists(out)
    with h5py.File(ck, "r") as f:
        assert "filmdem/engine_force" in f and "filmdem/stage_state" in f
    run(compact_command(out, ["--threads", "2", "--resume", ck]))
    assert not os.path.exists(ck), "a finished stage removes its checkpoint"
    diffs = same_h5(ref, out)
    assert not diffs, diffs[:5]


@test
def a_trajectory_survives_sigterm_and_resume_frame_for_frame():
    def frames(path):
        with h5py.File(path, "r") as f:
            g = f["particles/all"]
            return {f"{e}/{d}": g[f"{e}/{d}"][()] for e in ("position", "velocity")
                    for d in ("step", "time", "value")}
    ref, ref_traj = os.path.join(D, "tref.h5"), os.path.join(D, "tref.traj.h5")
    traj_args = ["--trajectory-every", "100", "--threads", "1"]
    run(compact_command(ref, ["--trajectory", ref_traj] + traj_args))
    out, traj = os.path.join(D, "tint.h5"), os.path.join(D, "tint.traj.h5")
    ck = out + ".checkpoint.h5"
    p = subprocess.Popen(compact_command(out, ["--trajectory", traj] + traj_args),
                         stderr=subprocess.PIPE)
    while not os.path.exists(ck) and p.poll() is None:
        time.sleep(0.05)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate()
    assert p.returncode == 128 + signal.SIGTERM, (p.returncode, err)
    # The frames up to the checkpoint are kept as segments; no trajectory at its path yet.
    assert not os.path.exists(traj)
    assert os.path.exists(traj + ".part0.h5")
    run(compact_command(out, ["--trajectory", traj, "--resume", ck] + traj_args))
    a, b = frames(ref_traj), frames(traj)
    assert len(a["position/step"]) > 3, a["position/step"]
    for k in a:
        assert a[k].shape == b[k].shape and (a[k] == b[k]).all(), (k, a[k].shape, b[k].shape)
    assert not [n for n in os.listdir(D) if n.startswith("tint.traj.h5.part")], os.listdir(D)
    # Without an interruption there are no segments left either, and the file is a film file.
    assert not [n for n in os.listdir(D) if n.startswith("tref.traj.h5.part")]
    run([tool("porosity"), ref_traj, "--samples", "1000", "-q"])


@test
def kill_9_never_leaves_a_broken_checkpoint_or_output():
    out = os.path.join(D, "killed.h5")
    ck = out + ".checkpoint.h5"
    for delay in (0.3, 0.9):
        p = subprocess.Popen(compact_command(out, every="200"))
        while not os.path.exists(ck) and p.poll() is None:
            time.sleep(0.02)
        time.sleep(delay)
        p.kill()
        p.wait()
        assert not os.path.exists(out)
        with h5py.File(ck, "r") as f:  # the checkpoint is whole: it was renamed into place
            assert f["filmdem/engine_force"].shape[1] == 3
    ref = os.path.join(D, "ref.h5")
    run(compact_command(out, ["--resume", ck]))
    assert not same_h5(ref, out)


@test
def bad_checkpoints_are_rejected_with_a_clear_message():
    eq = os.path.join(D, "eq.h5")
    out = os.path.join(D, "never.h5")
    # Truncated file.
    bad = os.path.join(D, "truncated.h5")
    with open(os.path.join(D, "ref.h5"), "rb") as src, open(bad, "wb") as dst:
        dst.write(src.read()[:5000])
    _, err = run(compact_command(out, ["--resume", bad]), expect=1)
    assert "truncated.h5" in err, err
    # A plain film (no stage state).
    _, err = run(compact_command(out, ["--resume", FILM]), expect=1)
    assert "stage_state" in err, err
    # Engine state that does not fit the film.
    broken = os.path.join(D, "broken.h5")
    with open(os.path.join(D, "ref.h5"), "rb") as src, open(broken, "wb") as dst:
        dst.write(src.read())
    with h5py.File(broken, "a") as f:
        data = f["filmdem/engine_force"][()]
        del f["filmdem/engine_force"]
        f["filmdem/engine_force"] = data[:-1]
    _, err = run(compact_command(out, ["--resume", broken]), expect=1)
    assert "engine" in err, err
    # Another stage's checkpoint, or other settings.
    other = [a if a != "5e-9" else "9e-9" for a in FAST]
    _, err = run([tool("dem-run"), "release", "--resume", os.path.join(D, "released.h5"), "-o", out]
                 + other, expect=2)
    assert "release-height" in err, err
    _, err = run([tool("dem-run"), "compact", "--resume", os.path.join(D, "released.h5"), "-o", out,
                  "--target-pressure", "1e6"] + FAST, expect=2)
    assert "stage release" in err, err
    for p in (out, out + ".checkpoint.h5"):
        assert not os.path.exists(p), p


@test
def rigid_variant_runs_the_protocol_and_writes_bodies_and_a_trajectory():
    eq = os.path.join(D, "eq_rigid.h5")
    c = os.path.join(D, "c_rigid.h5")
    traj = os.path.join(D, "traj_rigid.h5")
    run([tool("dem-run"), "equilibrate", FILM, "--bridges.model", "rigid", "-o", eq] + FAST)
    run([tool("dem-run"), "compact", eq, "--bridges.model", "rigid", "--target-pressure", "3e5",
         "--trajectory", traj, "--trajectory-every", "50", "-o", c] + FAST)
    with h5py.File(c, "r") as f:
        assert f["filmdem/engine_body"].shape[1] == 17
        q = f["particles/all/orientation/value"][-1]
        assert abs((q ** 2).sum(axis=1) - 1).max() < 1e-12
        labels = f["particles/all/aggregate"][()]
        # primaries of one body share its orientation
        first = {}
        for k, lab in enumerate(labels):
            first.setdefault(lab, k)
            assert (q[k] == q[first[lab]]).all()
    with h5py.File(traj, "r") as f:
        assert f["particles/all/position/value"].shape[0] >= 2
    xmf = os.path.join(D, "traj_rigid.xmf")
    run([tool("convert"), traj, "-o", xmf])
    assert "Temporal" in open(xmf).read() or "Collection" in open(xmf).read()


@test
def compact_that_cannot_reach_its_target_fails_without_output():
    out = os.path.join(D, "unreached.h5")
    _, err = run([tool("dem-run"), "compact", os.path.join(D, "eq.h5"), "--target-pressure", "1e9",
                  "--max-time", "2e-10", "-o", out] + FAST, expect=1)
    assert "not reached" in err, err
    assert not os.path.exists(out)
    _, err = run([tool("dem-run"), "compact", FILM, "-o", out] + FAST, expect=2)
    assert "--target-pressure" in err, err


finish()
