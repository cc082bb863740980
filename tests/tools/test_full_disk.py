"""Every writer on a full disk: exit 1 with one message naming the file and "No space left on
device", no crash, no partial or temporary file, and an earlier checkpoint intact and resumable bit
for bit. The disk is a small tmpfs mounted here, which needs root (as in CI); elsewhere the test
says it is skipped."""
import os
import shutil
import subprocess
import sys

from common import finish, run, same_h5, test, tmpdir, tool

NO_SPACE = "No space left on device"
D = tmpdir()
TINY = os.path.join(D, "tiny")
os.makedirs(TINY)


def mount_tiny(size):
    """A fresh tmpfs of `size` bytes at TINY (unmounting the last one)."""
    subprocess.run(["umount", TINY], stderr=subprocess.DEVNULL)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", TINY],
                       stderr=subprocess.PIPE)
    return r.returncode == 0


def fill(leave):
    """Fills TINY up to `leave` free bytes (0: completely full)."""
    st = os.statvfs(TINY)
    free = st.f_bavail * st.f_frsize
    fd = os.open(os.path.join(TINY, "filler"), os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    try:
        if free > leave:
            os.write(fd, b"\0" * (free - leave))
        while leave == 0:
            os.write(fd, b"\0" * 4096)
    except OSError:
        pass
    finally:
        os.close(fd)


def contents():
    return sorted(n for n in os.listdir(TINY) if n != "filler")


def fails_for_space(args, target, stdout_path=None, env=None):
    """Runs a writer whose output `target` does not fit; checks the clean failure."""
    out = open(stdout_path, "wb") if stdout_path else subprocess.PIPE
    p = subprocess.run(args, stdout=out, stderr=subprocess.PIPE, env=env)
    if stdout_path:
        out.close()
    err = p.stderr.decode(errors="replace")
    name = " ".join(os.path.basename(a) for a in args[:2])
    assert p.returncode == 1, f"{name}: exit {p.returncode}, expected 1\n{err}"
    assert NO_SPACE in err and target in err, f"{name}: message names neither {target} nor the cause: {err}"
    assert err.count("error:") == 1, f"{name}: not one message: {err}"
    return err


if os.geteuid() != 0 or not mount_tiny(4 << 20):
    print("skipped: mounting a size-limited tmpfs needs root (CI runs as root)")
    print("0 passed, 0 failed, 1 skipped")
    sys.exit(0)

FILM = os.path.join(D, "film.h5")
LIB = os.path.join(D, "lib.h5")
SCENE = os.path.join(D, "scene.ini")
run([tool("gen-aggregates"), "--primaries", "600", "--seed", "4", "-q", "-o", LIB])
run([tool("deposit"), LIB, "--box", "2e-7,2e-7", "--seed", "4", "-q", "-o", FILM])
with open(SCENE, "w") as f:
    f.write("effects = capillary,solvation,hertz,damping,sliding,rolling,bridges\n"
            "[bridges]\nmodel = elastic\n")
DEM = [tool("dem-run"), "run", FILM, "--config", SCENE, "--threads", "1", "-q"]
BRIDGED = os.path.join(D, "bridged.h5")  # fragments reads the bridges a dem-run stage creates
run(DEM + ["--steps", "1", "-o", BRIDGED])


@test
def every_writer_fails_cleanly_when_its_first_write_does_not_fit():
    mount_tiny(1 << 20)
    fill(0)
    t = lambda name: os.path.join(TINY, name)  # noqa: E731
    cases = [
        ([tool("gen-aggregates"), "--primaries", "2000", "-q", "-o", t("lib.h5")], t("lib.h5"), None),
        ([tool("deposit"), LIB, "--box", "2e-7,2e-7", "-q", "-o", t("film.h5")], t("film.h5"), None),
        ([tool("convert"), FILM, "-o", t("film.xyz")], t("film.xyz"), None),
        ([tool("convert"), FILM, "-o", t("film.xmf")], t("film.xmf"), None),
        ([tool("convert"), FILM, "-o", t("film.data")], t("film.data"), None),
        ([tool("convert"), FILM, "--to", "liggghts", "-o", t("film.data")], t("film.data"), None),
        ([tool("porosity"), FILM, "--target-error", "1e-2", "-q", "-o", t("p.h5")], t("p.h5"), None),
        ([tool("psd"), FILM, "--min-points", "2000", "--max-points", "2000", "-q", "-o", t("psd.h5")], t("psd.h5"), None),
        ([tool("porosity"), FILM, "--target-error", "1e-2", "--json", "-q"], "<stdout>", t("p.json")),
        ([tool("fragments"), BRIDGED, "--json", "-q"], "<stdout>", t("f.json")),
        (DEM + ["--steps", "20", "-o", t("out.h5")], t("out.h5"), None),
        (DEM + ["--steps", "40", "--table", t("t.tsv"), "-o", os.path.join(D, "o1.h5")], t("t.tsv"), None),
        (DEM + ["--steps", "40", "--trajectory", t("traj.h5"), "--trajectory-every", "10", "-o",
                os.path.join(D, "o2.h5")], t("traj.h5"), None),
        (DEM + ["--steps", "40", "--trajectory", t("traj.h5"), "--trajectory-every", "10",
                "--checkpoint-every", "20", "-o", os.path.join(D, "o3.h5")], t("traj.h5.part0.h5"), None),
        (DEM + ["--steps", "40", "--checkpoint-every", "20", "--checkpoint", t("ck.h5"), "-o",
                os.path.join(D, "o4.h5")], t("ck.h5"), None),
    ]
    for args, target, stdout_path in cases:
        fails_for_space(args, target, stdout_path)
        left = [n for n in contents() if n != os.path.basename(stdout_path or "")]
        assert left == [], f"{os.path.basename(args[0])}: left {left}"
        for n in contents():
            os.remove(os.path.join(TINY, n))
    for o in ("o1.h5", "o2.h5", "o3.h5", "o4.h5"):
        assert not os.path.exists(os.path.join(D, o)), f"{o} written by a run that failed"


def reference_run(name, extra):
    out = os.path.join(D, name)
    run(DEM + extra + ["-o", out])
    return out


@test
def an_earlier_checkpoint_survives_a_later_one_that_does_not_fit_and_resumes_bitwise():
    steps = ["--steps", "600", "--checkpoint-every", "200"]
    ref = reference_run("ref.h5", steps)
    size = os.path.getsize(ref)
    # Room for one checkpoint (about the output's size) but not for its successor beside it.
    mount_tiny(4 << 20)
    fill(int(1.5 * size))
    ck, diag = os.path.join(TINY, "ck.h5"), os.path.join(D, "diag")
    os.makedirs(diag, exist_ok=True)
    env = dict(os.environ, TMPDIR=diag)
    err = fails_for_space(DEM + steps + ["--checkpoint", ck, "-o", os.path.join(TINY, "out.h5")],
                          ck, env=env)
    assert contents() == ["ck.h5"], contents()
    # The failed state went where there was room, and the message says where.
    kept = os.path.join(diag, "out.h5.diagnostic.h5")
    assert os.path.exists(kept) and "state written to " + kept in err, err
    saved = os.path.join(D, "ck_saved.h5")
    shutil.copy(ck, saved)
    resumed = os.path.join(D, "resumed.h5")
    run(DEM + steps + ["--resume", saved, "-o", resumed])
    assert same_h5(ref, resumed) == [], same_h5(ref, resumed)[:5]


@test
def a_branch_whose_table_does_not_fit_leaves_no_output():
    # The outputs go where there is room, the tables to the full disk.
    fast = ["--ke-window", "1e-9", "--wall-speed", "10", "--observe-every", "200", "-q"]
    eq = os.path.join(D, "eq.h5")
    run([tool("dem-run"), "equilibrate", FILM, "-o", eq] + fast)
    mount_tiny(1 << 20)
    fill(0)
    pattern = os.path.join(D, "c{p}.h5")
    fails_for_space([tool("dem-run"), "compact", eq, "--target-pressure", "2e5,6e5", "--table",
                     os.path.join(TINY, "c{p}.tsv"), "-o", pattern] + fast,
                    os.path.join(TINY, "c0.2.tsv"))
    assert contents() == [], contents()
    assert not any(os.path.exists(os.path.join(D, n)) for n in ("c0.2.h5", "c0.6.h5"))


try:
    finish()
finally:
    subprocess.run(["umount", TINY], stderr=subprocess.DEVNULL)
