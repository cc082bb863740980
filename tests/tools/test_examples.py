"""Every example runs as written: the README's example commands (its "Tools" block, line by line,
with `build/` the tools under test) and the example of each tool's --help, each checked for what
its text says it produces. The help examples' inputs are the README's small films."""
import gzip
import json
import os
import re
import shutil
import subprocess

import h5py

from common import BIN, SOURCE, finish, run, test, tmpdir, tool

D = tmpdir()
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")


def shell(line, cwd):
    """Runs one example line as a shell would, `build/` and bare tool names resolving to BIN."""
    p = subprocess.run(line, shell=True, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       env=dict(ENV, PATH=os.path.abspath(BIN) + os.pathsep + ENV["PATH"]))
    out, err = p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")
    assert p.returncode == 0, f"{line}: exit {p.returncode}\n{err}"
    return out, err


def primaries(path):
    with h5py.File(path, "r") as f:
        return f["particles/all/radius"].shape[0]


def readme_example_lines():
    with open(os.path.join(SOURCE, "README.md")) as f:
        text = f.read()
    block = text[text.index("For example ("):]
    block = block[block.index("```\n") + 4:]
    block = block[:block.index("```")]
    lines = [ln.split("   #")[0].strip() for ln in block.splitlines() if ln.strip()]
    assert lines and all(ln.startswith("build/") for ln in lines), lines
    return [ln.replace("build/", os.path.abspath(BIN) + "/") for ln in lines]


README = os.path.join(D, "readme")
os.makedirs(README)


@test
def the_readmes_example_commands_run_as_written_and_make_what_they_say():
    lines = readme_example_lines()
    assert len(lines) == 6, lines
    # The pipe: gen-aggregates' library, deposited once whole.
    shell(lines[0], README)
    gen = lines[0].split("|")[0].replace("-o -", "-q -o lib.h5")
    shell(gen, README)
    with h5py.File(os.path.join(README, "lib.h5"), "r") as lib, \
            h5py.File(os.path.join(README, "film.h5"), "r") as film:
        r_lib = sorted(lib["particles/all/radius"][()])
        r_film = sorted(film["particles/all/radius"][()])
        assert len(r_film) == len(r_lib) and 2000 <= len(r_film) < 2200, (len(r_film), len(r_lib))
        assert r_film == r_lib  # the same primaries, each once
    out, _ = shell(lines[1], README)
    porosity = json.loads(out)["porosity"]
    assert 0.9 < porosity < 1, porosity
    shell(lines[2], README)
    assert primaries(os.path.join(README, "eq.h5")) == len(r_lib)
    shell(lines[3], README)  # one descent, two branches
    for p in ("0.4", "1.2"):
        with h5py.File(os.path.join(README, f"c{p}MPa.h5"), "r") as f:
            pressure = f["observables/pressure_upper/value"][()]
        assert pressure.max() >= float(p) * 1e6, (p, pressure.max())
    shell(lines[4], README)
    with h5py.File(os.path.join(README, "r1.2MPa.h5"), "r") as f:
        tools = [f[f"parameters/provenance/{k}"].attrs["tool"] for k in sorted(f["parameters/provenance"])]
    assert tools == ["gen-aggregates", "deposit", "dem-run", "dem-run", "dem-run"], tools
    shell(lines[5], README)
    with open(os.path.join(README, "r1.2MPa.xmf")) as f:
        xmf = f.read()
    assert "<Xdmf" in xmf and "r1.2MPa.h5" in xmf, xmf[:300]


def help_example(name):
    out, _ = run([tool(name), "--help"])
    text = out.decode()
    return text[text.index("Example:\n") + 9:].splitlines()[0].strip()


HELP = os.path.join(D, "help")
os.makedirs(HELP)


@test
def each_tools_help_example_runs_and_makes_what_it_says():
    # Inputs the examples name, taken from the README's run (small films) or the peers' test data.
    for src, dst in [("film.h5", "film.h5"), ("eq.h5", "eq.h5"), ("c1.2MPa.h5", "compacted.h5")]:
        shutil.copy(os.path.join(README, src), os.path.join(HELP, dst))
    shutil.copy(os.path.join(SOURCE, "workflows/demo/scene.ini"), os.path.join(HELP, "scene.ini"))
    with open(os.path.join(SOURCE, "tests/data/peers/liggghts.dump"), "rb") as f, \
            gzip.open(os.path.join(HELP, "dump.pack.gz"), "wb") as g:
        g.write(f.read())

    line = help_example("gen-aggregates")
    shell(line, HELP)
    assert primaries(os.path.join(HELP, "lib.h5")) >= 20000

    line = help_example("deposit")  # a pipe from gen-aggregates, into a film of its own name
    assert "| deposit -" in line, line
    shell(line.replace("film.h5", "deposited.h5"), HELP)
    shell(line.split("|")[0].replace("-o -", "-q -o pipe_lib.h5"), HELP)
    assert primaries(os.path.join(HELP, "deposited.h5")) == primaries(os.path.join(HELP, "pipe_lib.h5"))

    out, _ = shell(help_example("porosity"), HELP)
    assert 0.9 < json.loads(out)["porosity"] < 1, out

    out, _ = shell(help_example("psd"), HELP)
    r = json.loads(out)
    assert 0 < r["d2.5"] < r["d50"] < r["d97.5"] <= r["d_max"], r

    out, _ = shell(help_example("fragments"), HELP)
    r = json.loads(out)
    assert r["aggregates"] >= 1 and r["bridges_initial"] > 0, r

    line = help_example("dem-run")
    out_name = re.search(r"-o (\S+)$", line).group(1)
    shell(line, HELP)
    with h5py.File(os.path.join(HELP, out_name), "r") as f:
        assert f["observables/pressure_upper/value"][()].max() >= 1.2e6

    line = help_example("convert")
    shell(line, HELP)
    out_name = re.search(r"-o (\S+)$", line).group(1)
    with open(os.path.join(SOURCE, "tests/data/peers/liggghts.dump")) as f:
        last = f.read().split("ITEM: NUMBER OF ATOMS\n")[-1]
    assert primaries(os.path.join(HELP, out_name)) == int(last.split()[0])


finish()
