"""Foundation: tool conventions, the film format read from other writers, piping, bad input."""
import os
import pty
import subprocess

import h5py
import numpy as np

from common import finish, run, same_h5, test, tmpdir, tool, write_film_h5py

TOOLS = [t for t in ["convert", "gen-aggregates", "deposit", "porosity", "psd", "fragments", "dem-run"]
         if os.path.exists(tool(t))]
D = tmpdir()


@test
def every_tool_has_help_version_and_rejects_unknown_options():
    assert len(TOOLS) >= 3
    for t in TOOLS:
        out, _ = run([tool(t), "--help"])
        assert b"Example" in out and b"--output" in out, t
        out, _ = run([tool(t), "--version"])
        assert b"filmdem" in out and b"HDF5" in out, t
        _, err = run([tool(t), "--no-such-option"], expect=2)
        assert "no-such-option" in err, t


@test
def file_written_by_h5py_is_read():
    pos = np.array([[1e-8, 2e-8, 3e-8], [4e-8, 5e-8, 6e-8]])
    path = os.path.join(D, "h5py.h5")
    write_film_h5py(path, pos, [4e-9, 5e-9], aggregate=[7, 7])
    out, _ = run([tool("convert"), path, "--length-unit", "nm", "-o", "-", "--to", "xyz"])
    lines = out.decode().splitlines()
    assert lines[0] == "2"
    vals = [float(v) for v in lines[3].split()[1:5]]
    assert np.allclose(vals, [40, 50, 60, 5]), vals
    assert lines[2].split()[5] == "7"


@test
def lammps_style_h5md_is_read():
    # As LAMMPS `dump h5md` writes it: a group named after the dump group, time-dependent box edges,
    # species, positions in Angstrom, no radius (given with --radius).
    path = os.path.join(D, "lammps.h5")
    with h5py.File(path, "w") as f:
        f.create_group("h5md").attrs["version"] = np.array([1, 0])
        g = f.create_group("particles/atoms")
        box = g.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = np.array([b"periodic", b"periodic", b"periodic"], dtype="S8")
        e = box.create_group("edges")
        e.create_dataset("step", data=[0, 100])
        e.create_dataset("value", data=[[500.0, 500.0, 500.0], [500.0, 500.0, 500.0]])
        e["value"].attrs["unit"] = "Angstrom"
        p = g.create_group("position")
        p.create_dataset("step", data=[0, 100])
        p.create_dataset("time", data=[0.0, 0.5])
        p.create_dataset("value", data=np.array([[[10.0, 20, 30], [40, 50, 60], [70, 80, 90]],
                                                 [[11.0, 21, 31], [41, 51, 61], [71, 81, 91]]]))
        p["value"].attrs["unit"] = "Angstrom"
        s = g.create_group("species")
        s.create_dataset("step", data=[0, 100])
        s.create_dataset("value", data=np.array([[1, 1, 2], [1, 1, 2]], dtype=np.int32))
    out_h5 = os.path.join(D, "from_lammps.h5")
    _, err = run([tool("convert"), path, "-o", out_h5], expect=1)
    assert "radius" in err and "--radius" in err, err
    run([tool("convert"), path, "--radius", "4.5e-9", "-o", out_h5])
    with h5py.File(out_h5) as f:
        x = f["particles/all/position/value"][-1]
        assert np.allclose(x[2], [71e-10, 81e-10, 91e-10]), x
        assert np.allclose(f["particles/all/radius"][:], 4.5e-9)
        assert np.allclose(f["particles/all/box/edges"][:], 5e-8)
    run([tool("convert"), path, "--radius", "4.5e-9", "--frame", "0", "-o", out_h5])
    with h5py.File(out_h5) as f:
        assert np.allclose(f["particles/all/position/value"][-1][0], [10e-10, 20e-10, 30e-10])
    run([tool("convert"), path, "--radius", "4.5e-9", "--group", "nope", "-o", out_h5], expect=1)


@test
def piping_through_stdout_and_stdin_equals_the_file_route():
    lib_file, lib_pipe = os.path.join(D, "lib.h5"), os.path.join(D, "lib_pipe.h5")
    args = [tool("gen-aggregates"), "--aggregates", "20", "--seed", "5", "-q"]
    run(args + ["-o", lib_file])
    out, _ = run(args + ["-o", "-"])
    with open(lib_pipe, "wb") as f:
        f.write(out)
    assert same_h5(lib_file, lib_pipe) == []
    film_file, film_pipe = os.path.join(D, "film.h5"), os.path.join(D, "film_pipe.h5")
    dep = ["--aggregates", "20", "--box", "4e-7,4e-7", "--seed", "2", "-q"]
    run([tool("deposit"), lib_file] + dep + ["-o", film_file])
    with open(lib_file, "rb") as f:
        run([tool("deposit"), "-"] + dep + ["-o", film_pipe], stdin=f)
    assert same_h5(film_file, film_pipe) == []
    with h5py.File(film_file) as f:
        chain = sorted(f["parameters/provenance"].keys())
        assert [f["parameters/provenance"][k].attrs["tool"] for k in chain] == ["gen-aggregates", "deposit"]
        assert f["parameters/provenance"][chain[1]].attrs["seed"][0] == 2


@test
def config_files_set_options_and_the_command_line_wins():
    ini = os.path.join(D, "gen.ini")
    with open(ini, "w") as f:
        f.write("aggregates = 4\nseed = 5\ndf = 2.0\n")
    out = os.path.join(D, "cfg.h5")
    run([tool("gen-aggregates"), "--config", ini, "-q", "-o", out])
    with h5py.File(out) as f:
        e = f["parameters/provenance/0000"]
        assert e.attrs["seed"][0] == 5 and e["settings"].attrs["df"] == "2"
        assert len(set(f["particles/all/aggregate"][:])) == 4
    run([tool("gen-aggregates"), "--config", ini, "--seed", "9", "-q", "-o", out])
    with h5py.File(out) as f:
        assert f["parameters/provenance/0000"].attrs["seed"][0] == 9
    with open(ini, "a") as f:
        f.write("no_such_key = 1\n")
    _, err = run([tool("gen-aggregates"), "--config", ini, "-o", out], expect=2)
    assert "gen.ini" in err and "no_such_key" in err, err


@test
def binary_output_to_a_terminal_is_refused():
    master, slave = pty.openpty()
    p = subprocess.run([tool("gen-aggregates"), "--aggregates", "2", "-o", "-"], stdout=slave,
                       stderr=subprocess.PIPE)
    os.close(slave)
    os.close(master)
    assert p.returncode == 2 and b"terminal" in p.stderr


def bad_case(name, mutate, expect_in):
    path = os.path.join(D, name + ".h5")
    pos = np.array([[1e-8, 2e-8, 3e-8], [4e-8, 5e-8, 6e-8]])
    write_film_h5py(path, pos, [4e-9, 5e-9], bridges=[[0, 1]])
    with h5py.File(path, "a") as f:
        mutate(f)
    out = os.path.join(D, name + "_out.h5")
    _, err = run([tool("convert"), path, "-o", out], expect=1)
    assert expect_in in err, f"{name}: '{expect_in}' not in: {err}"
    assert path in err, err
    assert not os.path.exists(out), f"{name}: output left behind"
    assert not [x for x in os.listdir(D) if x.startswith(name + "_out.h5")], "temporary left behind"


@test
def every_bad_input_class_exits_1_naming_the_dataset_and_leaves_no_output():
    def replace(path, data):
        def m(f):
            unit = f[path].attrs.get("unit")
            del f[path]
            f.create_dataset(path, data=data)
            if unit is not None:
                f[path].attrs["unit"] = unit
        return m
    bad_case("missing_position", lambda f: f.__delitem__("particles/all/position"), "/particles/all/position")
    bad_case("missing_radius", lambda f: f.__delitem__("particles/all/radius"), "/particles/all/radius")
    bad_case("wrong_shape", replace("particles/all/position/value", np.zeros((1, 2, 2))), "position/value: wrong shape")
    bad_case("wrong_type", replace("particles/all/position/value", np.zeros((1, 2, 3), dtype=np.int32)), "position/value: wrong type")
    bad_case("nan", replace("particles/all/position/value", np.array([[[np.nan, 0, 3e-8], [0, 0, 3e-8]]])), "position/value: NaN")
    bad_case("inf", replace("particles/all/position/value", np.array([[[np.inf, 0, 3e-8], [0, 0, 3e-8]]])), "position/value: NaN or infinite")
    bad_case("negative_radius", replace("particles/all/radius", np.array([4e-9, -1e-9])), "radius: radius <= 0")
    bad_case("zero_radius", replace("particles/all/radius", np.array([0.0, 4e-9])), "radius: radius <= 0")
    bad_case("outside_box", replace("particles/all/position/value", np.array([[[1e-8, 2e-8, 3e-7], [0, 0, 3e-8]]])), "outside the non-periodic box")
    bad_case("bridge_index", replace("connectivity/sinter_bridges", np.array([[0, 5]])), "sinter_bridges: bridge 0")
    bad_case("bridge_state", lambda f: f.__delitem__("connectivity/sinter_bridge_state/rest_length"), "rest_length: missing")
    bad_case("bad_unit", lambda f: f["particles/all/radius"].attrs.__setitem__("unit", "kg"), "radius: unit 'kg' is not a length")
    bad_case("bad_boundary", lambda f: f["particles/all/box"].attrs.__setitem__("boundary", np.array(["periodic", "x", "none"], dtype=h5py.string_dtype())), "boundary")
    _, err = run([tool("convert"), os.path.join(D, "does_not_exist.h5"), "-o", os.path.join(D, "x.h5")], expect=1)
    assert "does_not_exist.h5" in err
    with open(os.path.join(D, "not_hdf5.h5"), "w") as f:
        f.write("hello")
    _, err = run([tool("convert"), os.path.join(D, "not_hdf5.h5"), "-o", os.path.join(D, "x.h5")], expect=1)
    assert "not an HDF5 file" in err
    assert not os.path.exists(os.path.join(D, "x.h5"))


@test
def text_sphere_lists_and_lammps_data_become_films():
    txt = os.path.join(D, "spheres.txt")
    with open(txt, "w") as f:
        f.write("# x y z r aggregate\n10 10 10 4.5 1\n19 10 10 4.5 1\n50 50 20 5 2\n")
    out = os.path.join(D, "spheres.h5")
    run([tool("convert"), txt, "--length-unit", "nm", "--box", "100,100,60", "-o", out])
    with h5py.File(out) as f:
        assert np.allclose(f["particles/all/position/value"][-1][1], [19e-9, 10e-9, 10e-9])
        assert list(f["particles/all/aggregate"][:]) == [1, 1, 2]
        assert list(f["particles/all/box"].attrs["boundary"]) == ["periodic", "periodic", "none"]
    with open(txt, "a") as f:
        f.write("1 2 3 -4 5\n")
    _, err = run([tool("convert"), txt, "--length-unit", "nm", "-o", out.replace(".h5", "2.h5")], expect=1)
    assert "line 5" in err and "radius" in err
    data = os.path.join(D, "in.data")
    with open(data, "w") as f:
        f.write("LAMMPS data file\n\n2 atoms\n1 atom types\n\n0 1e-7 xlo xhi\n0 1e-7 ylo yhi\n"
                "0 1e-7 zlo zhi\n\nAtoms # sphere\n\n1 1 9e-9 4230 1e-8 2e-8 3e-8\n"
                "2 1 1e-8 4230 2e-8 2e-8 3e-8\n\nVelocities\n\n1 0.1 0 0 0 0 0\n2 0 0 0 0 0 1e6\n")
    run([tool("convert"), data, "-o", out])
    with h5py.File(out) as f:
        assert np.allclose(f["particles/all/radius"][:], [4.5e-9, 5e-9])
        assert np.allclose(f["particles/all/velocity/value"][-1][0], [0.1, 0, 0])
        assert np.allclose(f["particles/all/angular_velocity/value"][-1][1], [0, 0, 1e6])


@test
def xdmf_sidecar_points_at_real_datasets():
    import xml.etree.ElementTree as ET
    film = os.path.join(D, "film.h5")
    xmf = os.path.join(D, "film.xmf")
    run([tool("convert"), film, "-o", xmf])
    root = ET.parse(xmf).getroot()
    items = [e for e in root.iter("DataItem") if e.get("Format") == "HDF"]
    assert items
    with h5py.File(film) as f:
        for e in items:
            fname, path = e.text.split(":")
            assert fname == "film.h5", fname
            dims = tuple(int(v) for v in e.get("Dimensions").split())
            assert f[path].shape == dims, (path, f[path].shape, dims)


finish()
