"""Helpers shared by the tool tests: run a built tool, compare HDF5 files, report like check.hpp."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../build")
SOURCE = os.environ.get("FILMDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))
_results = {"passed": 0, "failed": 0}


def tool(name):
    return os.path.join(BIN, name)


def run(args, stdin=None, expect=0, input_bytes=None):
    """Runs a command; checks the exit status; returns (stdout bytes, stderr text)."""
    p = subprocess.run(args, stdin=stdin, input=input_bytes, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"{' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n"
                             f"{p.stderr.decode(errors='replace')}")
    return p.stdout, p.stderr.decode(errors="replace")


def tmpdir():
    return tempfile.mkdtemp(prefix="filmdem_tooltest_")


def same_h5(a, b, skip=("/parameters",)):
    """True if two HDF5 files hold the same datasets and attributes (outside `skip`)."""
    diffs = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        def walk(name, obj):
            path = "/" + name
            if any(path.startswith(s) for s in skip):
                return
            if path not in fb:
                diffs.append(f"{path} missing in {b}")
                return
            other = fb[path]
            if isinstance(obj, h5py.Dataset):
                if obj.shape != other.shape or not np.array_equal(obj[()], other[()]):
                    diffs.append(f"{path} differs")
            for k, v in obj.attrs.items():
                if k not in other.attrs or not np.array_equal(np.asarray(v), np.asarray(other.attrs[k])):
                    diffs.append(f"{path}@{k} differs")
        fa.visititems(walk)
        fb.visititems(lambda n, o: diffs.append(f"/{n} missing in {a}")
                      if ("/" + n) not in fa and not any(("/" + n).startswith(s) for s in skip) else None)
    return diffs


def test(fn):
    try:
        fn()
        print(f"ok   {fn.__name__}")
        _results["passed"] += 1
    except Exception as e:  # noqa: BLE001 - every failure is reported
        print(f"FAIL {fn.__name__}: {e}")
        _results["failed"] += 1
    return fn


def finish():
    print(f"{_results['passed']} passed, {_results['failed']} failed")
    sys.exit(1 if _results["failed"] else 0)


def write_film_h5py(path, pos, radius, aggregate=None, boundary=("periodic", "periodic", "none"),
                    edges=(1e-7, 1e-7, 1e-7), offset=(0, 0, 0), unit="m", bridges=None):
    """Writes a film file with h5py following docs/file-format.md (independent of our writer)."""
    with h5py.File(path, "w") as f:
        f.create_group("h5md").attrs["version"] = np.array([1, 1])
        g = f.create_group("particles/all")
        box = g.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = np.array(boundary, dtype=h5py.string_dtype())
        box.create_dataset("edges", data=np.array(edges, dtype=float)).attrs["unit"] = unit
        box.create_dataset("offset", data=np.array(offset, dtype=float)).attrs["unit"] = unit
        p = g.create_group("position")
        p.create_dataset("step", data=np.array([0]))
        p.create_dataset("time", data=np.array([0.0])).attrs["unit"] = "s"
        p.create_dataset("value", data=np.asarray(pos)[None, ...]).attrs["unit"] = unit
        g.create_dataset("radius", data=np.asarray(radius)).attrs["unit"] = unit
        if aggregate is not None:
            g.create_dataset("aggregate", data=np.asarray(aggregate, dtype=np.int64))
        if bridges is not None:
            m = len(bridges)
            f.create_dataset("connectivity/sinter_bridges", data=np.asarray(bridges, dtype=np.int64))
            s = f.create_group("connectivity/sinter_bridge_state")
            for name, shape, u in [("rest_length", (m,), "m"), ("bridge_radius", (m,), "m"),
                                   ("normal_force", (m, 3), "N"), ("shear_force", (m, 3), "N"),
                                   ("twist_moment", (m, 3), "N m"), ("bend_moment", (m, 3), "N m"),
                                   ("break_time", (m,), "s"), ("break_position", (m, 3), "m"),
                                   ("break_sigma", (m,), "Pa"), ("break_tau", (m,), "Pa")]:
                fill = 1e-9 if name in ("rest_length", "bridge_radius") else 0.0
                s.create_dataset(name, data=np.full(shape, fill)).attrs["unit"] = u
            s.create_dataset("status", data=np.zeros(m, dtype=np.int8))
