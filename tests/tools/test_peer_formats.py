"""convert with the files of LAMMPS and LIGGGHTS: dumps (custom, atom, gzip, scaled coordinates,
frames) and data files (write_data: sphere, hybrid sphere bond, hybrid granular molecular), checked
against an independent parse of the same text. The committed samples in tests/data/peers were written
by Debian's lammps and liggghts (their input scripts are beside them). Where the programs are
installed, they write fresh files here, and read our data files and run with them (round trips)."""
import gzip
import os
import shutil
import subprocess

import h5py
import numpy as np

from common import SOURCE, finish, run, test, tmpdir, tool

D = tmpdir()
PEERS = os.path.join(SOURCE, "tests/data/peers")
LMP, LIGGGHTS = shutil.which("lmp"), shutil.which("liggghts")


def film(path):
    with h5py.File(path, "r") as f:
        g = f["particles/all"]
        return {"x": g["position/value"][-1], "r": g["radius"][()], "id": g["id"][()],
                "agg": g["aggregate"][()], "edges": g["box/edges"][()],
                "offset": g["box/offset"][()],
                "periodic": [(b.decode() if isinstance(b, bytes) else b) == "periodic"
                             for b in g["box"].attrs["boundary"]]}


def opener(path):
    return gzip.open(path, "rt") if path.endswith(".gz") else open(path)


def parse_dump(path, frame=-1):
    """Every frame of a dump as dicts of columns, with the box (an independent reader)."""
    frames = []
    with opener(path) as f:
        lines = f.read().split("\n")
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            n = int(lines[k + 3])
            flags = lines[k + 4].split()[3:]
            box = np.array([[float(v) for v in lines[k + 5 + a].split()[:2]] for a in range(3)])
            names = lines[k + 8].split()[2:]
            rows = np.array([[float(v) for v in lines[k + 9 + a].split()] for a in range(n)])
            frames.append({"box": box, "flags": flags,
                           "cols": {nm: rows[:, c] for c, nm in enumerate(names)}})
            k += 9 + n
        else:
            k += 1
    return frames[frame], len(frames)


def parse_data(path, layout):
    """Atoms of a data file; `layout` names the columns after id and type."""
    with open(path) as f:
        lines = f.read().split("\n")
    n = next(int(l.split()[0]) for l in lines if l.strip().endswith(" atoms"))
    box = np.array([[float(v) for v in l.split()[:2]] for l in lines if "lo " in l and "hi" in l])
    k = next(i for i, l in enumerate(lines) if l.startswith("Atoms"))
    rows = [l.split() for l in lines[k + 1:] if l.strip()][:n]
    cols = {nm: np.array([float(r[2 + c]) for r in rows]) for c, nm in enumerate(layout)}
    cols["id"] = np.array([int(r[0]) for r in rows])
    return box, cols


def check_dump(path, extra=(), frame=-1):
    out = os.path.join(D, os.path.basename(path) + f".{frame}.h5")
    run([tool("convert"), path, "--frame", str(frame), "-q", "-o", out, *extra])
    got, (want, _) = film(out), parse_dump(path, frame)
    c, box = want["cols"], want["box"]
    lo, L = box[:, 0], box[:, 1] - box[:, 0]
    if "x" in c:
        x = np.stack([c["x"], c["y"], c["z"]], axis=1)
    else:
        x = lo + np.stack([c["xs"], c["ys"], c["zs"]], axis=1) * L
    assert np.allclose(got["x"], x, rtol=0, atol=1e-15 * L.max()), path
    if "radius" in c or "diameter" in c:
        r = c["radius"] if "radius" in c else 0.5 * c["diameter"]
        assert np.allclose(got["r"], r, rtol=1e-15), path
    assert np.array_equal(got["id"], c["id"].astype(int)), path
    if "mol" in c:
        assert np.array_equal(got["agg"], c["mol"].astype(int)), path
    assert np.allclose(got["offset"], lo) and np.allclose(got["edges"], L), path
    assert got["periodic"] == [fl == "pp" for fl in want["flags"]], (path, got["periodic"])
    return got


def check_data(path, layout, extra=()):
    out = os.path.join(D, os.path.basename(path) + ".h5")
    run([tool("convert"), path, "-q", "-o", out, *extra])
    got, (box, c) = film(out), parse_data(path, layout)
    assert np.allclose(got["x"], np.stack([c["x"], c["y"], c["z"]], axis=1), rtol=1e-15), path
    assert np.allclose(got["r"], 0.5 * c["diameter"], rtol=1e-15), path
    assert np.array_equal(got["id"], c["id"]), path
    if "mol" in c:
        assert np.array_equal(got["agg"], c["mol"].astype(int)), path
    assert np.allclose(got["offset"], box[:, 0]) and np.allclose(got["edges"], box[:, 1] - box[:, 0])
    assert got["periodic"] == [True, True, False]
    return got


SPHERE = ["diameter", "density", "x", "y", "z"]
HYBRID = ["x", "y", "z", "diameter", "density", "mol"]


def check_samples(folder):
    check_dump(os.path.join(folder, "lammps_hybrid.dump"))
    check_dump(os.path.join(folder, "lammps_hybrid.dump"), frame=0)
    check_dump(os.path.join(folder, "lammps_sphere.dump"))
    check_dump(os.path.join(folder, "lammps_hybrid_scaled.dump.gz"))
    got = check_dump(os.path.join(folder, "lammps_hybrid_atom.dump"), ["--radius", "4e-9"])
    assert np.all(got["r"] == 4e-9)
    check_data(os.path.join(folder, "lammps_sphere.data"), SPHERE)
    check_data(os.path.join(folder, "lammps_hybrid.data"), HYBRID)
    if os.path.exists(os.path.join(folder, "liggghts.dump")):
        check_dump(os.path.join(folder, "liggghts.dump"))
        check_data(os.path.join(folder, "liggghts.data"), HYBRID)


@test
def committed_samples_of_both_programs_read_as_they_were_written():
    check_samples(PEERS)
    assert parse_dump(os.path.join(PEERS, "lammps_hybrid.dump"))[1] == 3  # frames 0, 5, 10


@test
def formats_are_told_from_the_files_first_lines_and_stdin_works():
    data = os.path.join(PEERS, "lammps_hybrid.data")
    a, b = os.path.join(D, "named.h5"), os.path.join(D, "piped.h5")
    run([tool("convert"), data, "-q", "-o", a])
    with open(data, "rb") as f:
        run([tool("convert"), "-", "-q", "-o", b], stdin=f)
    assert np.array_equal(film(a)["x"], film(b)["x"])
    # A film on stdin is a film, not text.
    c = os.path.join(D, "film_via_stdin.h5")
    with open(a, "rb") as f:
        run([tool("convert"), "-", "-q", "-o", c], stdin=f)
    assert np.array_equal(film(a)["x"], film(c)["x"])


@test
def asking_for_a_frame_the_dump_lacks_or_a_triclinic_box_is_an_error():
    dump = os.path.join(PEERS, "lammps_sphere.dump")
    _, err = run([tool("convert"), dump, "--frame", "7", "-o", os.path.join(D, "x.h5")], expect=1)
    assert "3 frames" in err, err
    tri = os.path.join(D, "tri.dump")
    with open(dump) as f, open(tri, "w") as g:
        text = f.read().replace("ITEM: BOX BOUNDS pp pp ff", "ITEM: BOX BOUNDS xy xz yz pp pp ff")
        text = text.replace("0 4.8000000000000000e-08\n", "0 4.8000000000000000e-08 1e-9\n", 1)
        g.write(text.replace("0 4.8000000000000000e-08\n", "0 4.8000000000000000e-08 0\n"))
    _, err = run([tool("convert"), tri, "-o", os.path.join(D, "tri.h5")], expect=1)
    assert "triclinic" in err, err
    assert not os.path.exists(os.path.join(D, "tri.h5"))


@test
def the_real_programs_files_read_as_they_wrote_them():
    if not LMP:
        print("  (lmp not installed: the committed samples stand in)")
        return
    work = os.path.join(D, "fresh")
    os.makedirs(work)
    shutil.copy(os.path.join(PEERS, "in.lammps"), work)
    for style, tag in [("hybrid sphere bond", "lammps_hybrid"), ("sphere", "lammps_sphere")]:
        subprocess.run([LMP, "-in", "in.lammps", "-var", "style", style, "-var", "tag", tag,
                        "-log", "none", "-screen", "none"], cwd=work, check=True)
    if LIGGGHTS:
        shutil.copy(os.path.join(PEERS, "in.liggghts"), work)
        subprocess.run([LIGGGHTS, "-in", "in.liggghts", "-log", "none", "-screen", "none"],
                       cwd=work, check=True)
    check_samples(work)


def our_film():
    path = os.path.join(D, "ours.h5")
    if not os.path.exists(path):
        run([tool("deposit"), "--primaries", "200", "--box", "2e-7,2e-7", "--seed", "4", "-q",
             "-o", path])
    return path


LMP_TRIP = """units si
atom_style {style}
boundary p p f
read_data film.data
pair_style granular
pair_coeff * * hertz/material 5.6e10 0.1 0.3 tangential linear_history 0.9 0 0.2
neighbor 2e-9 bin
comm_modify vel yes
timestep 1e-13
fix 1 all nve/sphere
dump d all custom 1 back.dump id {mol} x y z radius
dump_modify d format float %.17g
run 1
"""
LIGGGHTS_TRIP = """atom_style {style}
atom_modify map array
units si
boundary p p f
newton off
hard_particles yes
communicate single vel yes
read_data film.data
neighbor 2e-9 bin
fix m1 all property/global youngsModulus peratomtype 5.6e10
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.2
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-13
fix 1 all nve/sphere
dump d all custom 1 back.dump id {mol} x y z radius
dump_modify d format "{fmt}"
run 1
"""


def round_trip(program, script, to, style, mol):
    """Our film -> their data file -> they read it and run a step -> their dump -> our film."""
    ours = film(our_film())
    work = os.path.join(D, f"trip_{to}_{style.replace(' ', '_').replace('/', '_')}")
    os.makedirs(work)
    run([tool("convert"), our_film(), "--to", to, "--atom-style", style, "-q", "-o",
         os.path.join(work, "film.data")])
    fmt = "%d " + ("%d " if mol else "") + "%.17g %.17g %.17g %.17g"
    with open(os.path.join(work, "in.trip"), "w") as f:
        f.write(script.format(style=style, mol="mol" if mol else "", fmt=fmt))
    p = subprocess.run([program, "-in", "in.trip", "-log", "none"], cwd=work,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert p.returncode == 0 and "ERROR" not in p.stdout, p.stdout[-2000:]
    back = os.path.join(work, "back.h5")
    run([tool("convert"), os.path.join(work, "back.dump"), "--frame", "0", "-q", "-o", back])
    got = film(back)
    order = np.argsort(got["id"])
    assert np.array_equal(got["id"][order], ours["id"])
    assert np.allclose(got["x"][order], ours["x"], rtol=0, atol=1e-20)
    assert np.allclose(got["r"][order], ours["r"], rtol=1e-15)
    assert np.allclose(got["edges"], ours["edges"]) and got["periodic"] == ours["periodic"]
    if mol:
        assert np.array_equal(got["agg"][order], ours["agg"])


@test
def lammps_reads_our_data_files_and_runs():
    if not LMP:
        print("  (lmp not installed: skipped)")
        return
    round_trip(LMP, LMP_TRIP, "lammps", "sphere", False)
    round_trip(LMP, LMP_TRIP, "lammps", "hybrid sphere bond", True)


@test
def liggghts_reads_our_data_files_and_runs():
    if not LIGGGHTS:
        print("  (liggghts not installed: skipped)")
        return
    round_trip(LIGGGHTS, LIGGGHTS_TRIP, "liggghts", "granular", False)
    round_trip(LIGGGHTS, LIGGGHTS_TRIP, "liggghts", "hybrid granular molecular", True)


finish()
