"""Writes the demo report (Markdown, with PNG figures when matplotlib is there) from OUT.

    python3 summarize.py OUT "0.4 1.2 3.4" "settings text" [WALL_SPEED STUDY.json]

STUDY.json: workflows/wall-speed's summary (workflows/paper/wall_speed.json), from which the
report states what the paper's slower wall changes on films of this density and box.
"""
import json
import os
import sys

import h5py

out, pressures, settings = sys.argv[1], sys.argv[2].split(), sys.argv[3]
wall_speed = float(sys.argv[4]) if len(sys.argv) > 4 else None
study = None
if len(sys.argv) > 5 and os.path.exists(sys.argv[5]):
    with open(sys.argv[5]) as f:
        study = json.load(f)
# The demo's bridges are the 4.2 GPa ones: the study's rows of that model.
at_speed = None
if study and wall_speed is not None and wall_speed != float(study["reference"]):
    at_speed = {float(k): x for k, x in study["speeds"].items()}.get(wall_speed, {}).get("4.2")


def change(p, key, fmt, unit=""):
    """The study's change at the paper's wall speed against this one (reference minus this
    speed's mean, ± its standard error), marked where beyond twice that error."""
    e = (at_speed or {}).get(p, {}).get(key, {})
    if "delta" not in e:
        return "fewer than two of the study's seeds at both speeds" if e else "not measured"
    d, se = -e["delta"], e["se"]
    return f"{d:+{fmt}}{unit} ± {se:{fmt}}{unit}" + (" (beyond its error)" if abs(d) > 2 * se else "")


def load(name):
    with open(os.path.join(out, name)) as f:
        return json.load(f)


def series(name, key):
    with h5py.File(os.path.join(out, name), "r") as f:
        g = f[f"observables/{key}"]
        return g["time"][()], g["value"][()]


film, eq = load("film_porosity.json"), load("eq_porosity.json")
psd_film, psd_eq = load("film_psd.json"), load("eq_psd.json")
with h5py.File(os.path.join(out, "film.h5"), "r") as f:
    primaries = f["particles/all/radius"].shape[0]
    edges = f["particles/all/box/edges"][()]
print("# filmdem demo report\n")
print(f"A film of {primaries} primaries in a {edges[0] * 1e9:.0f} x {edges[1] * 1e9:.0f} nm periodic "
      f"box ({primaries / (edges[0] * edges[1] * 1e12):,.0f} per square micrometre) "
      "generated, deposited, equilibrated (`dem-run equilibrate`), compacted once with a "
      "branch at each pressure (`dem-run compact`) and each branch released (`dem-run release`).\n")
print(f"Faster than the paper: {settings} (paper: 0.5 m/s, 250 nm, 200 ns, equilibration about "
      "5 us) and a film of a quarter of the paper's areal density (600,000 primaries on 2 x 2 um): thick "
      "enough for a bulk region (where the solid-fraction profile is flat) once compacted, but its "
      "numbers still depend on the film's size (docs/accuracy.md)."
      + (f" What the fast wall changes is measured on films of this density and box with these "
         f"bridges ({len(study['seeds'])} seeds, docs/accuracy.md, \"Wall speed on films with a "
         f"bulk\"): the last column of the table beside the paper gives the change at the paper's "
         f"{float(study['reference']):g} m/s." if at_speed else "") + "\n")


def bulk(name):
    b = load(f"{name}_bulk.json")
    return "no bulk" if b.get("refused") else f"{b['porosity']:.4f} ({b['zmin'] * 1e9:.0f}-{b['zmax'] * 1e9:.0f} nm)"


print("| state | porosity, bulk (region) | porosity, whole film | transient porosity between walls | "
      "film height (nm) | pore d50 (nm, Q2 / volume) | bridges broken normal / tangential | "
      "median aggregate | single primaries |")
print("|---|---|---|---|---|---|---|---|---|")


def d50s(psd):
    return f"{psd['d50'] * 1e9:.1f} / {psd['d50_volume'] * 1e9:.1f}"


print(f"| deposited | {bulk('film')} | {film['porosity']:.4f} | | {film['film_height'] * 1e9:.1f} | "
      f"{d50s(psd_film)} | | | |")
print(f"| equilibrated | {bulk('eq')} | {eq['porosity']:.4f} | | {eq['film_height'] * 1e9:.1f} | "
      f"{d50s(psd_eq)} | | | |")
rows, released = [], {}
for p in pressures:
    r, psd, frag = (load(f"release-{p}_porosity.json"), load(f"release-{p}_psd.json"),
                    load(f"release-{p}_fragments.json"))
    _, phi_walls = series(f"compact-{p}.h5", "porosity_walls")
    rows.append((float(p), r["porosity"]))
    released[p] = (load(f"release-{p}_bulk.json"), psd, frag)
    print(f"| released from {p} MPa | {bulk(f'release-{p}')} | {r['porosity']:.4f} +- {r['standard_error']:.1e} | "
          f"{phi_walls[-1]:.4f} | {r['film_height'] * 1e9:.1f} | {d50s(psd)} | "
          f"{int(frag['bridges_broken_normal'])} / {int(frag['bridges_broken_tangential'])} of "
          f"{int(frag['bridges_initial'])} | {frag['median_size_initial']:.0f} -> "
          f"{frag['median_size']:.0f} | {100 * frag['single_fraction']:.1f}% |")
# The paper's values (Laube et al. 2018: sec. 3.1-3.4, Figs. 3-6) for the rows this run has: the
# experiment's porosity and median pore, and its 4.2 GPa simulation's breakage and aggregates.
PAPER = {"0.4": {"porosity": 0.83, "d50": 50, "median_initial": 35},
         "3.4": {"porosity": 0.76, "d50": 30, "broken": 1.5, "median": 27, "single": 10}}
shown = [p for p in pressures if p in PAPER]
if shown:
    print("\nBeside the paper (experiment: porosity and median pore; its 4.2 GPa simulation: "
          "bridges broken, median aggregate and single primaries; this film is far smaller and "
          "its wall faster, so these are orientation, not verdicts; docs/reproduction/report.md "
          "has the study's):\n")
    print("| after | quantity | paper | this run |" + (" at the paper's wall speed: change |"
                                                        if at_speed else "")
          + "\n|---|---|---|---|" + ("---|" if at_speed else ""))

    def beside(p, key, fmt, unit=""):
        return f" {change(p, key, fmt, unit)} |" if at_speed else ""

    for p in shown:
        b, psd, frag = released[p]
        ref = PAPER[p]
        whole = load(f"release-{p}_porosity.json")["porosity"]
        phi = f"no bulk (whole film {whole:.3f})" if b.get("refused") else f"{b['porosity']:.3f}"
        print(f"| {p} MPa | porosity (bulk) | {ref['porosity']:.2f} | {phi} |"
              + beside(p, "porosity_bulk", ".3f"))
        print(f"| {p} MPa | median pore d50 (Q2 / volume-weighted) | ~{ref['d50']} nm (Q2) | "
              f"{d50s(psd)} nm |" + beside(p, "d50_nm", ".1f", " nm"))
        if "broken" in ref:
            broken = 100 * (frag["broken_fraction_normal"] + frag["broken_fraction_tangential"])
            print(f"| {p} MPa | bridges broken | about {ref['broken']}% | {broken:.2f}% |"
                  + beside(p, "broken_normal_percent", ".2f", "%"))
        if "median_initial" in ref:
            print(f"| deposited | median aggregate (primaries) | {ref['median_initial']} | "
                  f"{frag['median_size_initial']:.0f} |" + (" |" if at_speed else ""))
        if "median" in ref:
            print(f"| {p} MPa | median aggregate (primaries) | {ref['median']} | "
                  f"{frag['median_size']:.0f} |" + beside(p, "median_size", ".1f"))
        if "single" in ref:
            print(f"| {p} MPa | single primaries (of aggregates) | {ref['single']}% | "
                  f"{100 * frag['single_fraction']:.1f}% |" + beside(p, "single_percent", ".1f", "%"))
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for p in pressures:
        _, gap = series(f"compact-{p}.h5", "film_height")
        _, pu = series(f"compact-{p}.h5", "pressure_upper")
        n = len(series(f"eq.h5", "film_height")[1])
        ax[0].plot(gap[n:] * 1e9, pu[n:] * 1e-6, label=f"to {p} MPa")
    ax[0].set_xlabel("film height (nm)")
    ax[0].set_ylabel("pressure on the upper wall (MPa)")
    ax[0].invert_xaxis()
    ax[0].legend()
    ax[1].plot([r[0] for r in rows], [r[1] for r in rows], "o-")
    ax[1].set_xlabel("compaction pressure (MPa)")
    ax[1].set_ylabel("porosity after release")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "compaction.png"), dpi=100)
    print("\n![pressure against film height; porosity after release](compaction.png)")
except ImportError:
    print("\n(matplotlib not installed: no figure)")
