"""The bad-input corpus: malformed files, impossible options and odd situations for every tool, each
case asserting the exit status (1 data, 2 usage), a fragment of the message, and that no output (nor
a temporary) is left. The films are generated here from one deposited film (600 primaries in a
200 x 200 nm box) by h5py edits; docs/file-format.md lists what is refused and why."""
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

from common import finish, run, test, tmpdir, tool

D = tmpdir()
FILM = os.path.join(D, "film.h5")
run([tool("deposit"), "--primaries", "600", "--box", "2e-7,2e-7", "-q", "-o", FILM])
FAST = ["--effects", "hertz,damping,sliding,rolling,bridges", "--threads", "1"]  # quick starts
CASES = []


def variant(name, edit):
    """A copy of FILM changed by edit(h5py.File)."""
    path = os.path.join(D, name + ".h5")
    shutil.copy(FILM, path)
    with h5py.File(path, "a") as f:
        edit(f)
    return path


def replace(dataset, value):
    def edit(f):
        unit = f[dataset].attrs.get("unit")
        del f[dataset]
        f.create_dataset(dataset, data=value)
        if unit is not None:
            f[dataset].attrs["unit"] = unit
    return edit


def leftovers(prefix):
    """Files named after an output: its temporaries (a failed stage's documented diagnostic dump,
    OUT.diagnostic.h5, is kept on purpose)."""
    return [x for x in os.listdir(D) if x.startswith(prefix) and x != prefix and
            not x.endswith(".diagnostic.h5")]


def case(name, args, status, fragment, out=None, stdin=None, timeout=60):
    """One corpus case: `out` is the output that must not exist afterwards (default D/name.out)."""
    out = out if out is not None else os.path.join(D, name + ".out")
    CASES.append((name, args, status, fragment, out, stdin, timeout))


def check_case(name, args, status, fragment, out, stdin, timeout):
    args = [a.replace("{out}", out) if isinstance(a, str) else a for a in args]
    with open(stdin, "rb") if stdin else open(os.devnull, "rb") as f:
        p = subprocess.run(args, stdin=f, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           timeout=timeout)
    err = p.stderr.decode(errors="replace")
    problems = []
    if p.returncode != status:
        problems.append(f"exit {p.returncode}, expected {status}")
    if fragment.lower() not in err.lower():
        problems.append(f"message lacks '{fragment}'")
    if out and os.path.exists(out):
        problems.append(f"output {out} exists")
    if out and leftovers(os.path.basename(out)):
        problems.append(f"temporaries left: {leftovers(os.path.basename(out))}")
    if "terminate called" in err or "Segmentation" in err or "_M_" in err:
        problems.append("a raw library message or crash")
    return problems, err


# ---- files ----------------------------------------------------------------------------------
bad_files = {
    "nan_box_offset": (replace("particles/all/box/offset", np.array([np.nan, 0, 0])), "box/offset"),
    "inf_box_edge": (replace("particles/all/box/edges", np.array([np.inf, 2e-7, 1e-7])), "edges"),
    "radius_wider_than_box": (lambda f: f["particles/all/radius"].__setitem__(0, 1.5e-7),
                              "wider than the periodic box"),
    "position_wrong_rank": (replace("particles/all/position/value", np.zeros(5)), "position"),
    "position_scalar": (replace("particles/all/position/value", 1.0), "position"),
    "radius_negative": (lambda f: f["particles/all/radius"].__setitem__(3, -1e-9), "radius"),
    "radius_nan": (lambda f: f["particles/all/radius"].__setitem__(3, np.nan), "radius"),
    "aggregate_float": (replace("particles/all/aggregate", np.zeros(600)), "aggregate"),
}
for name, (edit, frag) in bad_files.items():
    path = variant(name, edit)
    for t, extra in [("porosity", []), ("psd", ["--min-points", "200"]), ("fragments", []),
                     ("convert", []), ("dem-run", ["run", "--steps", "1"] + FAST)]:
        if t == "dem-run":
            case(f"{t}_{name}", [tool(t), "run", path, "--steps", "1", *FAST, "-o", "{out}"], 1,
                 frag)
        else:
            case(f"{t}_{name}", [tool(t), path, *extra, "-o", "{out}"], 1, frag,
                 out=os.path.join(D, f"{t}_{name}.out.h5"))


def bridges_edit(pairs):
    def edit(f):
        n = len(pairs)
        if "connectivity" in f:
            del f["connectivity"]
        f.create_dataset("connectivity/sinter_bridges", data=np.array(pairs, dtype=np.int64))
        s = f.create_group("connectivity/sinter_bridge_state")
        for nm, shape, u in [("rest_length", (n,), "m"), ("bridge_radius", (n,), "m"),
                             ("normal_force", (n, 3), "N"), ("shear_force", (n, 3), "N"),
                             ("twist_moment", (n, 3), "N m"), ("bend_moment", (n, 3), "N m"),
                             ("break_time", (n,), "s"), ("break_position", (n, 3), "m"),
                             ("break_sigma", (n,), "Pa"), ("break_tau", (n,), "Pa")]:
            fill = 1e-8 if nm in ("rest_length", "bridge_radius") else 0.0
            s.create_dataset(nm, data=np.full(shape, fill)).attrs["unit"] = u
        s.create_dataset("status", data=np.zeros(n, dtype=np.int8))
    return edit


for name, pairs, frag in [("self_bridge", [[0, 1], [4, 4]], "joins particle 4 to itself"),
                          ("duplicate_bridge", [[0, 1], [2, 3], [0, 1]], "duplicates bridge 0"),
                          ("reversed_bridge", [[0, 1], [1, 0]], "duplicates bridge 0"),
                          ("bridge_out_of_range", [[0, 700]], "out of range")]:
    path = variant(name, bridges_edit(pairs))
    case(f"fragments_{name}", [tool("fragments"), path, "-o", "{out}"], 1, frag)
    case(f"dem-run_{name}", [tool("dem-run"), "run", path, "--steps", "1", *FAST, "-o", "{out}"],
         1, frag)
NARROW = os.path.join(D, "narrow_box.h5")
write = __import__("common").write_film_h5py
write(NARROW, np.array([[4e-9, 4e-9, 10e-9], [11e-9, 11e-9, 10e-9]]), [4.5e-9, 4.5e-9],
      edges=(15e-9, 15e-9, 30e-9))
case("dem-run_box_narrower_than_the_range", [tool("dem-run"), "run", NARROW, "--steps", "1",
                                             *FAST, "-o", "{out}"], 1, "(15 nm along x)")
TINY = os.path.join(D, "tiny_radius.h5")
write(TINY, np.array([[5e-9, 5e-9, 10e-9], [45e-9, 45e-9, 10e-9]]), [0.2e-9, 4.5e-9],
      edges=(100e-9, 100e-9, 30e-9))
case("dem-run_radius_below_the_model", [tool("dem-run"), "run", TINY, "--steps", "1", *FAST,
                                        "-o", "{out}"], 1, "diameter 0.4 nm")
case("convert_missing_file", [tool("convert"), os.path.join(D, "nope.h5"), "-o", "{out}"], 1,
     "nope.h5", out=os.path.join(D, "cmf.h5"))
case("porosity_not_hdf5", [tool("porosity"), os.path.join(D, "corpus_text.h5"), "-o", "{out}"],
     1, "not an HDF5 file")
with open(os.path.join(D, "corpus_text.h5"), "w") as f:
    f.write("hello\n")
case("convert_text_no_spheres", [tool("convert"), os.path.join(D, "corpus_empty.txt"), "-o",
                                 "{out}"], 1, "no spheres found", out=os.path.join(D, "cts.h5"))
with open(os.path.join(D, "corpus_empty.txt"), "w") as f:
    f.write("# nothing\n")
with open(os.path.join(D, "spheres.txt"), "w") as f:
    f.write("10 10 10 4.5 1\n19 10 10 4.5 1\n-50 50 20 5 2\n")
case("convert_box_too_small", [tool("convert"), os.path.join(D, "spheres.txt"), "--length-unit",
                               "nm", "--box", "100,100,15", "-o", "{out}"], 1,
     "outside the box along z", out=os.path.join(D, "cbts.h5"))

# ---- options --------------------------------------------------------------------------------
for t, opt, val, frag in [
        ("porosity", "--seed", "-1", "--seed"), ("porosity", "--samples", "-5", "--samples"),
        ("porosity", "--target-error", "nan", "--target-error"),
        ("porosity", "--target-error", "-1e-3", "--target-error"),
        ("porosity", "--bin-width", "1e-30", "--bin-width"),
        ("porosity", "--flat-tolerance", "2", "--flat-tolerance"),
        ("porosity", "--smooth-length", "0", "--smooth-length"),
        ("porosity", "--points-per-10nm", "0", "--points-per-10nm"),
        ("psd", "--min-points", "-1", "--min-points"), ("psd", "--max-points", "0", "--max-points"),
        ("psd", "--tolerance", "inf", "--tolerance"), ("psd", "--batch", "0", "--batch"),
        ("psd", "--d-min", "-1e-9", "--d-min"),
        ("fragments", "--z-bin", "1e-30", "--z-bin"),
        ("deposit", "--aggregates", "-3", "--aggregates"),
        ("deposit", "--height", "nan", "--height"),
        ("gen-aggregates", "--aggregates", "-3", "--aggregates"),
        ("dem-run", "--steps", "-4", "--steps"), ("dem-run", "--dt", "nan", "--dt"),
        ("dem-run", "--threads", "-2", "--threads")]:
    args = [tool(t)] + ([] if t in ("deposit", "gen-aggregates") else
                        (["run"] if t == "dem-run" else []) + [FILM])
    case(f"{t}_{opt[2:]}_{val}", args + [opt, val, "-o", "{out}"], 2, frag)
case("psd_min_above_max", [tool("psd"), FILM, "--min-points", "500", "--max-points", "100",
                           "-o", "{out}"], 2, "exceeds --max-points")
case("porosity_config_folder", [tool("porosity"), FILM, "--config", D, "-o", "{out}"], 2,
     "is a folder")
case("porosity_empty_output", [tool("porosity"), FILM, "-o", ""], 2, "empty file name", out="")
case("porosity_output_is_input", [tool("porosity"), FILM, "-o", FILM], 2, "is the input", out="")
case("psd_output_is_input", [tool("psd"), FILM, "-o", FILM], 2, "is the input", out="")
case("fragments_output_is_input", [tool("fragments"), FILM, "-o", FILM], 2, "is the input", out="")
case("dem-run_output_is_input", [tool("dem-run"), "run", FILM, "--steps", "1", "-o", FILM], 2,
     "is the input", out="")
case("porosity_missing_folder", [tool("porosity"), FILM, "-o", os.path.join(D, "no/such/x.h5")],
     2, "does not exist", out=os.path.join(D, "no/such/x.h5"))
ro = os.path.join(D, "readonly")
os.makedirs(ro)
os.chmod(ro, 0o555)
if os.geteuid() != 0:  # root writes anywhere: the check cannot fail there
    case("dem-run_readonly_folder", [tool("dem-run"), "run", FILM, "--steps", "1", "-o",
                                     os.path.join(ro, "x.h5")], 2, "not writable",
         out=os.path.join(ro, "x.h5"))
case("dem-run_table_missing_folder", [tool("dem-run"), "run", FILM, "--steps", "1", "--table",
                                      os.path.join(D, "no/t.tsv"), "-o", "{out}"], 2,
     "does not exist")
case("deposit_unreachable_height", [tool("deposit"), "--height", "1e-3", "-o", "{out}"], 1,
     "--max-primaries", timeout=30)
LIB = os.path.join(D, "lib20.h5")
run([tool("gen-aggregates"), "--aggregates", "20", "--seed", "2", "-q", "-o", LIB])
case("deposit_beyond_the_library", [tool("deposit"), LIB, "--aggregates", "21", "--box",
                                    "3e-7,3e-7", "-o", "{out}"], 1, "--reuse-library")
case("deposit_height_beyond_the_library", [tool("deposit"), LIB, "--height", "5e-6", "--box",
                                           "3e-7,3e-7", "-o", "{out}"], 1, "--reuse-library")

# ---- stages and checkpoints -------------------------------------------------------------------
RUN = os.path.join(D, "run_stage.h5")
run([tool("dem-run"), "run", FILM, "--steps", "10", *FAST, "-q", "-o", RUN])
case("compact_unreachable_target",
     [tool("dem-run"), "compact", FILM, *FAST, "--target-pressure", "1e15", "--wall-speed", "50",
      "-o", "{out}"], 1, "not reached", timeout=120)
COMPACT = os.path.join(D, "compacted.h5")
run([tool("dem-run"), "compact", FILM, *FAST, "--target-pressure", "2e5", "--wall-speed", "20",
     "-q", "-o", COMPACT])
case("compact_an_already_compacted_film", [tool("dem-run"), "compact", COMPACT, *FAST,
                                           "--target-pressure", "1e5", "-o", "{out}"], 1,
     "already presses on the upper wall")


def checkpoint_of(film, name):
    """A checkpoint of a run stopped by SIGTERM after its first scheduled checkpoint."""
    out = os.path.join(D, name + ".h5")
    ck = out + ".checkpoint.h5"
    p = subprocess.Popen([tool("dem-run"), "run", film, "--steps", "100000000", *FAST,
                          "--checkpoint-every", "20", "-q", "-o", out])
    for _ in range(600):
        if os.path.exists(ck):
            break
        time.sleep(0.05)
    time.sleep(0.2)
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=60) == 143
    assert os.path.exists(ck)
    return out, ck


OUT1, CK = checkpoint_of(FILM, "interrupted")
OTHER = os.path.join(D, "other_film.h5")
run([tool("deposit"), "--primaries", "600", "--box", "2e-7,2e-7", "--seed", "9", "-q", "-o",
     OTHER])
case("resume_with_another_film", [tool("dem-run"), "run", OTHER, "--steps", "100000000", *FAST,
                                  "--checkpoint-every", "20", "--resume", CK, "-o", "{out}"], 1,
     "belongs to another film")
for name, ds in [("position_at_build", "filmdem/engine_position_at_build"),
                 ("force", "filmdem/engine_force"), ("contact_history", "filmdem/contact_history")]:
    bad = os.path.join(D, f"ck_nan_{name}.h5")
    shutil.copy(CK, bad)
    with h5py.File(bad, "a") as f:
        if ds in f:
            v = f[ds][()]
            v.flat[2] = np.nan
            f[ds][...] = v
    case(f"resume_nan_{name}", [tool("dem-run"), "run", FILM, "--steps", "100000000", *FAST,
                                "--checkpoint-every", "20", "--resume", bad, "-o", "{out}"], 1,
         "NaN")


@test
def every_corpus_case_fails_cleanly():
    failures = []
    slow = []
    for c in CASES:
        t0 = time.time()
        try:
            problems, err = check_case(*c)
        except subprocess.TimeoutExpired:
            problems, err = [f"no answer within {c[6]} s (a hang)"], ""
        if problems:
            failures.append(f"{c[0]}: {'; '.join(problems)}\n    {err.strip()[:300]}")
        if time.time() - t0 > 2:
            slow.append(f"{c[0]} {time.time() - t0:.1f} s")
    print(f"  {len(CASES)} cases" + (f"; slowest: {', '.join(slow)}" if slow else ""))
    assert not failures, "\n".join(failures)


@test
def compact_of_a_run_stage_output_compacts():
    # The run stage had no walls: its recorded wall heights (both 0) are not walls to start from.
    out = os.path.join(D, "compact_of_run.h5")
    _, err = run([tool("dem-run"), "compact", RUN, *FAST, "--target-pressure", "1e5",
                  "--wall-speed", "20", "-o", out])
    steps = int(err.split("dem-run compact: ")[1].split(" steps")[0])
    assert steps > 1000, err
    with h5py.File(out) as f:
        assert f["observables/pressure_upper/value"][-1] >= 1e5


@test
def a_signal_while_the_stage_prepares_leaves_a_checkpoint():
    # The adhesion tables of the full model take seconds to build; a SIGTERM then is kept until
    # the stage loop, which checkpoints after its first step.
    out = os.path.join(D, "early.h5")
    p = subprocess.Popen([tool("dem-run"), "run", FILM, "--steps", "100000000", "-q", "-o", out],
                         stderr=subprocess.PIPE)
    time.sleep(0.3)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, (p.returncode, err)
    assert os.path.exists(out + ".checkpoint.h5"), err
    assert b"--resume" in err, err


@test
def stale_temporaries_of_a_killed_write_are_removed_at_the_next_start():
    out = os.path.join(D, "stale.h5")
    # A pid that is not running: the largest one the kernel hands out, plus one.
    with open("/proc/sys/kernel/pid_max") as f:
        dead = int(f.read()) + 1
    junk = [f"{out}.checkpoint.h5.tmp.{dead}.123", f"{out}.tmp.{dead}.456"]
    for j in junk:
        open(j, "w").close()
    run([tool("dem-run"), "run", FILM, "--steps", "2", *FAST, "-q", "-o", out])
    assert not any(os.path.exists(j) for j in junk)


@test
def the_table_moves_to_stderr_when_the_results_file_goes_to_stdout():
    out, err = run([tool("porosity"), FILM, "--region", "all", "--samples", "20000", "-o", "-"])
    assert out[:8] == b"\x89HDF\r\n\x1a\n"
    assert "porosity" in err and "standard_error" in err


@test
def an_unreachable_porosity_error_stops_at_max_samples_with_exit_1():
    _, err = run([tool("porosity"), FILM, "--region", "all", "--target-error", "1e-9",
                  "--max-samples", "300000"], expect=1)
    assert "not reached" in err and "--max-samples" in err


finish()
