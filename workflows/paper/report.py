"""The reproduction report of the paper workflow: Markdown with PNG figures (analogues of the paper's
Figs. 1-7) and a table of our numbers beside the paper's, from the HDF5 and JSON outputs in OUT.

    python3 report.py OUT --variants "elastic15 ..." --pressures "0.4 ..." --settings "..."
"""
import argparse
import json
import os

import h5py
import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--variants", required=True)
ap.add_argument("--pressures", required=True)
ap.add_argument("--settings", default="")
ap.add_argument("--region", default="bulk", help="the region the workflow analyses (REGION)")
ap.add_argument("--wall-speed", type=float, help="the wall speed of the run (m/s)")
ap.add_argument("--wall-corrections",
                help="workflows/wall-speed's summary.json: the measured change of each quantity "
                     "between the paper's wall speed and others, stated beside the rows")
a = ap.parse_args()
OUT, VARIANTS, PRESSURES = a.out, a.variants.split(), a.pressures.split()
LABEL = {"elastic15": "elastic bridges, 15 GPa", "elastic4.2": "elastic bridges, 4.2 GPa",
         "rigid": "rigid aggregates", "single": "single primaries"}
# Paper (Laube et al.): experiment and the 4.2 GPa simulation (text of sections 3.1-3.3).
EXPERIMENT_POROSITY = {0.4: 0.83, 3.4: 0.76}
EXPERIMENT_D50 = {0.4: 50e-9, 3.4: 30e-9}


def path(name):
    return os.path.join(OUT, name)


def results(name):
    with h5py.File(path(name), "r") as f:
        return {k: f["results"][k][()] for k in f["results"]}


def observable(name, key):
    with h5py.File(path(name), "r") as f:
        g = f[f"observables/{key}"]
        return g["step"][()], g["value"][()]


def porosity(case):
    with open(path(f"release_{case}_porosity.json")) as f:
        return json.load(f)


def stage_rows(name, key, after):
    """The rows of a series recorded by the last stage (after the input's last step)."""
    step, value = observable(name, key)
    return value[step > after]


figures = []

# The wall-speed study (workflows/wall-speed, docs/accuracy.md "Wall speed on films with a bulk"):
# for this run's wall speed, the change of each quantity measured against the paper's speed on
# films of another size (its film and seeds are named in the text). Each correction is the
# reference's mean minus this speed's, with the standard error of that difference.
WALL_MODEL = {"elastic15": "15", "elastic4.2": "4.2", "single": "single"}
wall = None
if a.wall_corrections and a.wall_speed is not None:
    with open(a.wall_corrections) as f:
        w = json.load(f)
    ref = float(w["reference"])
    if a.wall_speed != ref:
        at = {float(k): x for k, x in w["speeds"].items()}.get(a.wall_speed)
        wall = {"ref": ref, "at": at, "film": w["film"], "seeds": w["seeds"],
                "reference": w["speeds"].get(w["reference"], {})}


def wall_correction(v, pressure, key):
    """(correction, standard error) to this quantity at the paper's wall speed, or None where the
    study has no such row or no difference with two seeds on both sides."""
    if not wall or not wall["at"] or v not in WALL_MODEL:
        return None
    by_p = {float(k): x for k, x in wall["at"].get(WALL_MODEL[v], {}).items() if k != "chain_minutes"}
    e = by_p.get(float(pressure), {}).get(key, {})
    return (-e["delta"], e["se"]) if "delta" in e else None


def wall_value(v, pressure, key, value):
    """This value at the paper's wall speed where the measured correction lies beyond twice its
    standard error, else None."""
    c = wall_correction(v, pressure, key)
    return value + c[0] if c is not None and abs(c[0]) > 2 * c[1] else None


def wall_cell(v, pressure, key, value, ok, fmt="{:.3f}", unit=""):
    """The column beside a row: the value at the paper's speed with the measured correction and
    the verdict there, where the correction lies beyond twice its standard error; else the
    correction only (the verdict stands)."""
    c = wall_correction(v, pressure, key)
    if c is None:
        if wall and wall["at"] and v in WALL_MODEL:
            return "fewer than two of the study's seeds have it at both speeds"
        return "not measured"
    d, se = c
    text = f"{fmt.replace('{:', '{:+').format(d)} ± {fmt.format(se)}{unit}"
    if abs(d) <= 2 * se:
        return text + ", within its error"
    return f"{fmt.format(value + d)}{unit} ({text}): {'yes' if ok(value + d) else 'no'}"


def wall_statement(cases, ok):
    """For a statement on porosities: where any of (variant, pressure, key, value) moves beyond
    its error at the paper's wall speed, those values and whether the statement holds there."""
    moved = [wall_value(*c) for c in cases]
    if all(m is None for m in moved):
        return ""
    at = [c[3] if m is None else m for c, m in zip(cases, moved)]
    return (f"; at the paper's {wall['ref']:g} m/s (measured correction): "
            + " / ".join(f"{x:.3f}" for x in at) + f", holds: {'yes' if ok(at) else 'no'}")


def save(fig, name, caption):
    fig.tight_layout()
    fig.savefig(path(name), dpi=100)
    plt.close(fig)
    figures.append((name, caption))


P = [float(p) for p in PRESSURES]
phi = {v: [porosity(f"{v}_{p}")["porosity"] for p in PRESSURES] for v in VARIANTS}
# The region each released film was analysed in: the workflow's REGION, or the whole film where
# a film has no bulk (the Makefile falls back and the files record it).
phi_region = {v: [porosity(f"{v}_{p}")["region"] for p in PRESSURES] for v in VARIANTS}
vp = {v: [porosity(f"{v}_{p}")["particle_volume"] for p in PRESSURES] for v in VARIANTS}
psd = {v: [results(f"release_{v}_{p}_psd.h5") for p in PRESSURES] for v in VARIANTS}
elastic = [v for v in VARIANTS if v.startswith("elastic")]  # the variants with bridges
frag = {v: [results(f"release_{v}_{p}_fragments.h5") for p in PRESSURES] for v in elastic}

# Fig. 1: the deposited film coloured by aggregate (x-z projection).
with h5py.File(path("film.h5"), "r") as f:
    x = f["particles/all/position/value"][-1]
    r = f["particles/all/radius"][()]
    agg = f["particles/all/aggregate"][()]
    edges = f["particles/all/box/edges"][()]
fig, ax = plt.subplots(figsize=(5, 6))
ax.scatter(x[:, 0] * 1e9, x[:, 2] * 1e9, s=(r * 1e9) ** 2 * 0.15, c=agg % 20, cmap="tab20", lw=0)
ax.set_xlabel("x (nm)")
ax.set_ylabel("z (nm)")
ax.set_aspect("equal")
save(fig, "fig1_film.png", "Fig. 1: the deposited film (x-z projection), coloured by aggregate")

# Fig. 2: pressure against film height during compaction, and transient porosity against pressure.
top = PRESSURES[-1]
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for v in VARIANTS:
    with h5py.File(path(f"eq_{v}.h5"), "r") as f:
        after = f["observables/kinetic_energy/step"][-1]
    h = stage_rows(f"compact_{v}_{top}.h5", "film_height", after)
    pu = stage_rows(f"compact_{v}_{top}.h5", "pressure_upper", after)
    pw = stage_rows(f"compact_{v}_{top}.h5", "porosity_walls", after)
    ax[0].plot(h * 1e9, pu * 1e-6, label=LABEL.get(v, v))
    ax[1].plot(pu * 1e-6, pw, label=LABEL.get(v, v))
ax[0].invert_xaxis()
ax[0].set_xlabel("film height (nm)")
ax[0].set_ylabel("pressure on the upper wall (MPa)")
ax[1].set_xlabel("pressure (MPa)")
ax[1].set_ylabel("transient porosity between the walls")
ax[0].legend(fontsize=8)
save(fig, "fig2_compaction.png", f"Fig. 2: (a) pressure against film height and (b) transient "
     f"porosity against pressure while compacting to {top} MPa")

# Fig. 3: equilibrium porosity and equivalent volume against pressure, with the experiment.
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for v in VARIANTS:
    ax[0].plot(P, phi[v], "o-", label=LABEL.get(v, v))
    veq = [V / (1 - f) for V, f in zip(vp[v], phi[v])]
    ax[1].plot(P, np.array(veq) * 1e18, "o-", label=LABEL.get(v, v))
# The paper's text gives the experimental end points only (its Fig. 3 has the others).
ax[0].plot(list(EXPERIMENT_POROSITY), list(EXPERIMENT_POROSITY.values()), "ks", label="experiment")
ax[0].set_xlabel("compaction pressure (MPa)")
ax[0].set_ylabel("porosity after release")
ax[1].set_xlabel("compaction pressure (MPa)")
ax[1].set_ylabel("equivalent volume V_p/(1 - phi) (um^3)")
ax[0].legend(fontsize=8)
save(fig, "fig3_porosity.png", "Fig. 3: equilibrium porosity (a) and equivalent volume (b) "
     "against the compaction pressure; squares: experiment (paper)")

# Fig. 4: Q2 pore size distributions (first variant) and box plots of every variant.
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
v0 = VARIANTS[0]
for p, res in zip(PRESSURES, psd[v0]):
    ax[0].semilogx(res["diameter"] * 1e9, res["Q2"], label=f"{p} MPa")
ax[0].set_xlabel("pore diameter (nm)")
ax[0].set_ylabel("Q2 (area-weighted cumulative)")
ax[0].set_title(LABEL.get(v0, v0), fontsize=9)
ax[0].legend(fontsize=8)
width = 0.8 / len(VARIANTS)
for k, v in enumerate(VARIANTS):
    stats = [{"med": res["d50"] * 1e9, "q1": res["d25"] * 1e9, "q3": res["d75"] * 1e9,
              "whislo": res["d2.5"] * 1e9, "whishi": res["d97.5"] * 1e9, "fliers": []}
             for res in psd[v]]
    pos = [i + (k - (len(VARIANTS) - 1) / 2) * width for i in range(len(P))]
    b = ax[1].bxp(stats, positions=pos, widths=width * 0.9, patch_artist=True, showfliers=False)
    for box in b["boxes"]:
        box.set_facecolor(f"C{k}")
ax[1].set_xticks(range(len(P)))
ax[1].set_xticklabels(PRESSURES)
ax[1].set_xlabel("compaction pressure (MPa)")
ax[1].set_ylabel("pore diameter (nm): 2.5, 25, 50, 75, 97.5 %")
save(fig, "fig4_psd.png", "Fig. 4: (a) Q2 pore size distributions, (b) box plots (colours: "
     + ", ".join(f"C{k} {LABEL.get(v, v)}" for k, v in enumerate(VARIANTS)) + ")")

# Fig. 5: broken bridges by mode against pressure (variants with bridges).
if elastic:
    fig, ax = plt.subplots(figsize=(5, 4))
    for v in elastic:
        ax.plot(P, [100 * f["broken_fraction_normal"] for f in frag[v]], "o-",
                label=f"{LABEL.get(v, v)}: normal")
        ax.plot(P, [100 * f["broken_fraction_tangential"] for f in frag[v]], "x--",
                label=f"{LABEL.get(v, v)}: tangential")
    ax.set_xlabel("compaction pressure (MPa)")
    ax.set_ylabel("broken bridges (% of initial)")
    ax.legend(fontsize=7)
    save(fig, "fig5_broken.png", "Fig. 5: fraction of broken sinter bridges by mode")

    # Fig. 6: where bridges broke (the weaker variant at the highest pressure), x-z.
    v = elastic[-1]
    with h5py.File(path(f"release_{v}_{top}.h5"), "r") as f:
        x = f["particles/all/position/value"][-1]
        st = f["connectivity/sinter_bridge_state"]
        status, where = st["status"][()], st["break_position"][()]
    fig, ax = plt.subplots(1, 2, figsize=(9, 4))
    ax[0].scatter(x[:, 0] * 1e9, x[:, 2] * 1e9, s=1, c="0.7")
    broken = status != 0
    ax[0].scatter(where[broken, 0] * 1e9, where[broken, 2] * 1e9, s=8, c="r")
    ax[0].set_xlabel("x (nm)")
    ax[0].set_ylabel("z (nm)")
    # Ten bins over the film, whatever its scale (the fragments tool bins by a fixed width).
    if broken.any():
        counts, edges = np.histogram(where[broken, 2], bins=10)
        ax[1].bar(0.5 * (edges[1:] + edges[:-1]) * 1e9, counts, width=np.diff(edges).mean() * 1e9 * 0.9)
    ax[1].set_xlabel("z of broken bridges (nm)")
    ax[1].set_ylabel("count")
    save(fig, "fig6_broken_positions.png",
         f"Fig. 6: broken bridges ({LABEL.get(v, v)}, {top} MPa): positions and z histogram")

    # Fig. 7: aggregate size distributions Q0 before and after.
    fig, ax = plt.subplots(figsize=(5, 4))
    s0 = np.sort(frag[elastic[0]][0]["sizes_initial"])
    ax.step(s0, np.arange(1, len(s0) + 1) / len(s0), where="post", c="k", label="initial")
    for v in elastic:
        for p, f in zip(PRESSURES, frag[v]):
            if p in (PRESSURES[0], top):
                s = np.sort(f["sizes"])
                ax.step(s, np.arange(1, len(s) + 1) / len(s), where="post",
                        label=f"{LABEL.get(v, v)}, {p} MPa")
    ax.set_xscale("log")
    ax.set_xlabel("aggregate size (primaries)")
    ax.set_ylabel("Q0")
    ax.legend(fontsize=7)
    save(fig, "fig7_aggregates.png", "Fig. 7: aggregate size distributions Q0")

with open(path("film_porosity.json")) as f:
    film = json.load(f)
print("# Reproduction of the compaction study (Laube et al., Powder Technology 2018)\n")
print(f"Scale and settings: {a.settings}. The paper: 600,000 primaries, 2 x 2 um, wall 0.5 m/s, "
      "equilibration about 5 us, release 250 nm, 200 ns steady. Reduced settings change the "
      "numbers; docs/accuracy.md measures by how much for wall speed, time step, skin and tables"
      + (f"; the wall speed's measured change of each quantity stands beside its row below "
         f"(films with a bulk, {wall['film'].replace('_', ' primaries per um^2, ')} nm box, "
         f"{len(wall['seeds'])} seeds)" if wall else "") + ".\n")
print(f"Deposited film: porosity {film['porosity']:.4f} (region {film['region']}, {round(film['zmin'] * 1e9)}-"
      f"{film['zmax'] * 1e9:.0f} nm).\n")
whole = [f"{LABEL.get(v, v)} at {PRESSURES[k]} MPa" for v in VARIANTS for k in range(len(P))
         if phi_region[v][k] != a.region]
if whole:
    print(f"Analysed as the whole film, having no {a.region} region after release (its flat "
          f"part thinner than the rule needs): {', '.join(whole)}. Those rows are marked; a whole "
          "film's porosity includes its rough surfaces and lies above its bulk's.\n")


def region_mark(v, k):
    return "" if phi_region[v][k] == a.region else " (whole film)"


# Each row beside the paper's value, with the tolerance counted as agreement (the paper gives its
# numbers without spreads: these are ours, stated in the table).
if wall:
    print(f"The last column: at the paper's {wall['ref']:g} m/s instead of {a.wall_speed:g} m/s, the "
          f"change measured by the wall-speed study (docs/accuracy.md, \"Wall speed on films with a "
          f"bulk\": {wall['film'].replace('_', ' primaries per um^2 in a ')} nm box, seeds "
          f"{', '.join(wall['seeds'])}), ± its standard error; where it lies beyond twice that "
          "error, the value and the verdict it gives. Rigid aggregates were not in that study.\n")
    print("| quantity | paper | tolerance | ours | within | at the paper's wall speed |\n"
          "|---|---|---|---|---|---|")
else:
    print("| quantity | paper | tolerance | ours | within |\n|---|---|---|---|---|")


def row(quantity, paper, tol, ours, ok, at_paper_speed="not measured"):
    print(f"| {quantity} | {paper} | {tol} | {ours} | {'yes' if ok else 'no'} |"
          + (f" {at_paper_speed} |" if wall else ""))


def broken_total(fr):
    return fr["broken_fraction_normal"] + fr["broken_fraction_tangential"]


i0, i1 = 0, len(P) - 1
P_EXP = {0.4: 0.83, 3.4: 0.76}
D_EXP = {0.4: 50e-9, 3.4: 30e-9}
for v in VARIANTS:
    for i in (i0, i1):
        if P[i] in P_EXP:
            within = lambda x, e=P_EXP[P[i]]: abs(x - e) <= 0.02  # noqa: E731
            key = "porosity_bulk" if phi_region[v][i] == "bulk" else "porosity_all"
            row(f"porosity after {PRESSURES[i]} MPa, {LABEL.get(v, v)}",
                f"experiment {P_EXP[P[i]]:.2f}", "± 0.02", f"{phi[v][i]:.3f}{region_mark(v, i)}",
                within(phi[v][i]), wall_cell(v, P[i], key, phi[v][i], within))
for v in VARIANTS:
    for i in (i0, i1):
        if P[i] in D_EXP:
            d = psd[v][i]["d50"]
            # The paper's Fig. 4 is Q2 (docs/model.md, "Which distribution the paper shows"): the
            # verdict is Q2's; the volume-weighted median stands beside it (older psd results
            # without it show Q2 alone).
            dv = psd[v][i].get("d50_volume")
            beside = f" (volume-weighted {dv * 1e9:.1f} nm)" if dv else ""
            within = lambda x, e=D_EXP[P[i]] * 1e9: abs(x - e) <= 5  # noqa: E731
            row(f"median pore d50 (Q2) after {PRESSURES[i]} MPa, {LABEL.get(v, v)}",
                f"experiment ~{D_EXP[P[i]] * 1e9:.0f} nm (15 GPa: < 3 nm below)", "± 5 nm",
                f"{d * 1e9:.1f} nm{beside}{region_mark(v, i)}", abs(d - D_EXP[P[i]]) <= 5e-9,
                wall_cell(v, P[i], "d50_nm", d * 1e9, within, "{:.1f}", " nm"))
for v in elastic:
    fr = frag[v][i1]
    total = broken_total(fr)
    weak = "4.2" in v
    broken_ok = (lambda x: abs(x - 1.5) <= 0.5) if weak else (lambda x: x == 0)
    # The study's broken fraction is the tensile one: at both speeds there every broken bridge
    # broke in tension.
    row(f"bridges broken at {PRESSURES[i1]} MPa, {LABEL.get(v, v)}",
        "1.5%, almost all normal" if weak else "none", "± 0.5%" if weak else "0",
        f"{100 * total:.2f}% ({100 * fr['broken_fraction_normal']:.2f}% normal)",
        abs(total - 0.015) <= 0.005 if weak else total == 0,
        wall_cell(v, P[i1], "broken_normal_percent", 100 * total, broken_ok, "{:.2f}", "%"))
    if weak:
        im = min(range(len(P)), key=lambda k: abs(P[k] - 1.1))
        fm = frag[v][im]
        row(f"median aggregate initially / at {PRESSURES[im]} / {PRESSURES[i1]} MPa, "
            f"{LABEL.get(v, v)}", "35 / 31 (1.10 MPa) / 27", "± 3",
            f"{fr['median_size_initial']:.0f} / {fm['median_size']:.0f} / {fr['median_size']:.0f}",
            abs(fr["median_size_initial"] - 35) <= 3 and abs(fr["median_size"] - 27) <= 3,
            f"at {PRESSURES[i1]} MPa: " + wall_cell(
                v, P[i1], "median_size", fr["median_size"],
                lambda x: abs(fr["median_size_initial"] - 35) <= 3 and abs(x - 27) <= 3, "{:.1f}"))
        row(f"single primaries at {PRESSURES[im]} / {PRESSURES[i1]} MPa, {LABEL.get(v, v)}",
            "6% / 10% of aggregates", "± 3%",
            f"{100 * fm['single_fraction']:.1f}% / {100 * fr['single_fraction']:.1f}%",
            abs(fr["single_fraction"] - 0.10) <= 0.03 and abs(fm["single_fraction"] - 0.06) <= 0.03,
            f"at {PRESSURES[i1]} MPa: " + wall_cell(
                v, P[i1], "single_percent", 100 * fr["single_fraction"],
                lambda x: abs(x - 10) <= 3 and abs(fm["single_fraction"] - 0.06) <= 0.03, "{:.1f}",
                "%"))

print("\nThe paper's trends:\n")
print("| trend | holds here |\n|---|---|")


def trend(text, ok, why=""):
    print(f"| {text} | {'yes' if ok else 'no'}{f' ({why})' if why and not ok else ''} |")


if {"rigid", "single"} <= set(VARIANTS) and elastic:
    order = all(phi["rigid"][k] > max(phi[v][k] for v in elastic) > phi["single"][k]
                for k in range(len(P)))
    mixed = any(region_mark(v, k) for v in VARIANTS for k in range(len(P)))
    trend("porosity: rigid aggregates > elastic bridges > single primaries, at every pressure"
          + (" (some films analysed whole, see above)" if mixed else ""), order)
not_falling = [f"{LABEL.get(v, v)} {PRESSURES[k]} -> {PRESSURES[k + 1]} MPa: "
               f"{phi[v][k]:.4f} -> {phi[v][k + 1]:.4f}"
               for v in VARIANTS for k in range(len(P) - 1) if not phi[v][k] > phi[v][k + 1]]
trend("porosity falls with the pressure (every variant, every step)", not not_falling,
      "; ".join(not_falling))
for v in elastic:
    fr = frag[v][i1]
    total = broken_total(fr)
    if "4.2" in v:
        trend(f"{LABEL.get(v, v)}: about 1.5% of bridges broken at {PRESSURES[i1]} MPa "
              "(0.5-3%), almost all (>= 90%) in normal mode",
              0.005 <= total <= 0.03 and fr["broken_fraction_normal"] >= 0.9 * total)
        broken = [broken_total(f) for f in frag[v]]
        trend(f"{LABEL.get(v, v)}: broken bridges grow with the pressure",
              all(a <= b for a, b in zip(broken, broken[1:])))
        trend(f"{LABEL.get(v, v)}: the median aggregate shrinks and single primaries appear",
              fr["median_size"] < fr["median_size_initial"] and fr["single_fraction"] > 0)
    else:
        trend(f"{LABEL.get(v, v)}: no bridge breaks", total == 0)

# The paper's statements of its results (sections 3.1-3.4 and the conclusions), one row each, with
# its words, our number and whether it holds here. A "no" names its measured cause where one is
# known (docs/model.md, docs/accuracy.md), or says it is unexplained.
CAUSE = {
    "psd": "what is reported, not the search: the paper's Q2 is read as area-weighted; no cut-off "
           "up to 5 nm moves its median by more than 5 nm (docs/accuracy.md, psd: the cut-off); "
           "the deposited film's pores are 70 nm (Q2) before compaction and neither contact radii nor "
           "the region explain the rest (psd: what moves the median pore): unexplained",
    "range": "the 1/D weight makes crevices at contacts, of every size down to the cut-off, the "
             "smallest 2.5% of the pore area (docs/accuracy.md, psd: the cut-off)",
    "breakage": "the bridge rules (f_create 1.05-1.2, lambda 0.40-0.56), the authors' conventions "
                "and the film size move it within the seeds' spread (docs/accuracy.md, Breakage and "
                "fragments at 4.2 GPa)",
}


def study_cell(entry, fmt="{:.2f}"):
    m = fmt.format(entry["mean"])
    return f"{m} ± {fmt.format(entry['sd'])}" if "sd" in entry else m


# The wall speed's part in the breakage rows, from the study's 4.2 GPa films at the top pressure.
def breakage_wall_text():
    if a.wall_speed is not None and wall is None and a.wall_corrections:
        return "; the wall moves at the paper's speed"
    if not wall or not wall["at"]:
        return "; the wall speed's effect is not measured at this speed"
    hi_p = {float(k): k for k in wall["reference"].get("4.2", {}) if k != "chain_minutes"}
    k = hi_p.get(float(PRESSURES[-1]))
    if k is None:
        return "; the wall speed's effect is not measured at this pressure"
    r, x = wall["reference"]["4.2"][k], wall["at"]["4.2"][k]
    return (f"; nor does the wall speed (docs/accuracy.md, Wall speed on films with a bulk, 4.2 GPa "
            f"after {k} MPa): at {wall['ref']:g} m/s {study_cell(r['broken_normal_percent'])}% "
            f"broken and a median aggregate of {study_cell(r['median_size'], '{:.1f}')}, at "
            f"{a.wall_speed:g} m/s {study_cell(x['broken_normal_percent'])}% and "
            f"{study_cell(x['median_size'], '{:.1f}')}")


CAUSE["breakage"] += breakage_wall_text() + ": unexplained"
print("\nThe paper's statements (sections 3.1-3.4, conclusions), one row each:\n")
print("| section | the paper says | ours | holds | where not, why |\n|---|---|---|---|---|")


def statement(section, words, ours, ok, cause="unexplained"):
    why = "" if ok else cause
    print(f"| {section} | {words} | {ours} | {'yes' if ok else 'no'} | {why} |")


def nearest(pressure):
    return min(range(len(P)), key=lambda k: abs(P[k] - pressure))


def transient(v, k):
    """Porosity between the walls when the descent reached pressure k (the branch's last row)."""
    _, pw = observable(f"compact_{v}_{PRESSURES[k]}.h5", "porosity_walls")
    return pw[-1]


fmt = lambda xs: " / ".join(f"{x:.3f}" for x in xs)  # noqa: E731
if elastic and {"rigid", "single"} <= set(VARIANTS):
    # 3.1: the three stages of the pressure-height curve, read on the first elastic variant's
    # descent: (1) the pressure first rises, (2) a plateau over at least a fifth of the height
    # lost where it stays below a tenth of the final pressure, (3) a last tenth of the height
    # lost that brings at least half of the final pressure.
    v = elastic[0]
    with h5py.File(path(f"eq_{v}.h5"), "r") as f:
        after = f["observables/kinetic_energy/step"][-1]
    hh = stage_rows(f"compact_{v}_{top}.h5", "film_height", after)
    pp = stage_rows(f"compact_{v}_{top}.h5", "pressure_upper", after)
    lost = (hh[0] - hh) / max(hh[0] - hh[-1], 1e-30)
    low = lost[pp < 0.1 * pp[-1]]
    plateau = (low.max() - low.min()) if len(low) else 0.0
    p_late = pp[lost <= 0.9]
    late_rise = (pp[-1] - (p_late[-1] if len(p_late) else 0.0)) / max(pp[-1], 1e-30)
    first = pp[: max(2, len(pp) // 20)]
    statement("3.1", "three stages while compacting: a quick initial rise, a plateau with the height "
              "massively reduced, a steep final rise (Fig. 2a)",
              f"{LABEL.get(v, v)}: pressure rises from {first[0] * 1e-6:.2f} MPa; below a tenth of "
              f"the final pressure over {100 * plateau:.0f}% of the height lost; the last tenth "
              f"brings {100 * late_rise:.0f}% of it", first[-1] > first[0] and plateau >= 0.2
              and late_rise >= 0.5)
    ks = range(len(P))
    tr = {w: [transient(w, k) for k in ks] for w in VARIANTS}
    statement("3.1", "at a given pressure, rigid aggregates the highest porosity, single particles "
              "the lowest (transient, Fig. 2b)",
              f"rigid {fmt(tr['rigid'])}; single {fmt(tr['single'])} ({PRESSURES[0]}-{top} MPa)",
              all(tr["rigid"][k] > max(tr[w][k] for w in elastic) > tr["single"][k] for k in ks))
    e0 = elastic[0]
    statement("3.1", "elastic bridges intermediate, significantly closer to the single particles",
              f"{LABEL.get(e0, e0)} {fmt(tr[e0])}",
              all(tr[e0][k] - tr["single"][k] < tr["rigid"][k] - tr[e0][k] for k in ks))
    if "elastic15" in VARIANTS and "elastic4.2" in VARIANTS:
        d = [tr["elastic15"][k] - tr["elastic4.2"][k] for k in ks]
        statement("3.1", "15 -> 4.2 GPa: marginally smaller transient porosities",
                  "differences " + " / ".join(f"{x:+.3f}" for x in d),
                  all(0 <= x < 0.02 for x in d))
    lo, hi = nearest(0.4), nearest(3.4)
    band = 0.02
    # The experiment's numbers are at 0.4 and 3.4 MPa: its rows need those pressures.
    paper_pressures = 0.4 in P and 3.4 in P
    if paper_pressures:
        statement("3.2", "rigid aggregates largely overestimate the porosity at all pressures",
                  f"{phi['rigid'][lo]:.3f} / {phi['rigid'][hi]:.3f} against 0.83 / 0.76",
                  phi["rigid"][lo] > 0.83 + band and phi["rigid"][hi] > 0.76 + band)
        def key(w, k):
            return "porosity_bulk" if phi_region[w][k] == "bulk" else "porosity_all"

        def cases(w):
            return [(w, P[k], key(w, k), phi[w][k]) for k in (lo, hi)]

        single_ok = lambda x: x[0] >= 0.83 - band and x[1] < 0.76 - band  # noqa: E731
        statement("3.2", "single primaries underestimate the porosity except at the smallest pressure",
                  f"{phi['single'][lo]:.3f} / {phi['single'][hi]:.3f} against 0.83 / 0.76"
                  + wall_statement(cases("single"), single_ok),
                  single_ok([phi["single"][lo], phi["single"][hi]]))
        if "elastic15" in VARIANTS:
            f15 = phi["elastic15"]
            match_ok = lambda x: abs(x[1] - 0.76) <= band and abs(x[0] - 0.83) > band  # noqa: E731
            statement("3.2", "15 GPa: a perfect match at all pressures except the smallest (±0.02 here)",
                      f"{f15[lo]:.3f} / {f15[hi]:.3f} against 0.83 / 0.76"
                      + wall_statement(cases("elastic15"), match_ok), match_ok([f15[lo], f15[hi]]))
        if "elastic15" in VARIANTS and "elastic4.2" in VARIANTS:
            d = [phi["elastic15"][k] - phi["elastic4.2"][k] for k in ks]
            statement("4", "4.2 GPa: a slight underestimation of the porosity against 15 GPa",
                      "15 GPa minus 4.2 GPa " + " / ".join(f"{x:+.3f}" for x in d),
                      all(0 <= x < 0.02 for x in d))
        if "elastic15" in VARIANTS:
            d = [psd["elastic15"][k]["d50"] for k in (lo, hi)]
            statement("3.3", "15 GPa: median pores less than 3 nm below the experiment's (about 50 / 30 "
                      "nm)", f"{d[0] * 1e9:.1f} / {d[1] * 1e9:.1f} nm (Q2)",
                      all(0 <= e - x < 3e-9 for x, e in zip(d, (50e-9, 30e-9))), CAUSE["psd"])
            q = psd["elastic15"]
            statement("3.3", "about 95% of the pore sizes between 10 and 100 nm (every PSD)",
                      " ; ".join(f"{PRESSURES[k]} MPa {q[k]['d2.5'] * 1e9:.1f}-{q[k]['d97.5'] * 1e9:.1f} nm"
                                 for k in (lo, hi)),
                      all(q[k]["d2.5"] >= 8e-9 and q[k]["d97.5"] <= 120e-9 for k in (lo, hi)),
                      CAUSE["range"])
            statement("3.3", "the simulated d97.5 below the experiment's (pores above 100 nm there)",
                      " / ".join(f"{q[k]['d97.5'] * 1e9:.0f} nm" for k in ks),
                      all(q[k]["d97.5"] < 100e-9 for k in ks))
            width = {w: np.log(psd[w][hi]["d75"] / psd[w][hi]["d25"]) for w in ("rigid", "single", "elastic15")}
            statement("3.3", f"rigid aggregates and single primaries: larger pores than 15 GPa, the PSD "
                      f"narrower for rigid, broader for single ({top} MPa)",
                      "d50 " + ", ".join(f"{w} {psd[w][hi]['d50'] * 1e9:.1f} nm" for w in ("rigid", "single", "elastic15"))
                      + "; ln(d75/d25) " + ", ".join(f"{w} {width[w]:.2f}" for w in width),
                      psd["rigid"][hi]["d50"] > psd["elastic15"][hi]["d50"]
                      and psd["single"][hi]["d50"] > psd["elastic15"][hi]["d50"]
                      and width["rigid"] < width["elastic15"] < width["single"])
    for w in elastic:
        b = [100 * broken_total(f) for f in frag[w]]
        if "4.2" not in w:
            statement("3.4", "15 GPa: no bridge breaks at any pressure",
                      " / ".join(f"{x:.2f}%" for x in b), all(x == 0 for x in b))
            continue
        fit = np.polyfit(P, b, 1)
        resid = np.array(b) - np.polyval(fit, P)
        r2 = 1 - (resid ** 2).sum() / max(((np.array(b) - np.mean(b)) ** 2).sum(), 1e-30)
        statement("3.4", "4.2 GPa: broken bridges grow linearly with the pressure",
                  " / ".join(f"{x:.2f}%" for x in b) + f" (R^2 of a line {r2:.3f})",
                  fit[0] > 0 and r2 >= 0.9)
        statement("3.4", "4.2 GPa: 1.5% broken at 3.4 MPa (±0.5% here)", f"{b[hi]:.2f}%",
                  abs(b[hi] - 1.5) <= 0.5, CAUSE["breakage"])
        fr = frag[w][hi]
        statement("3.4", "almost all bridges break in normal (tensile) mode (>= 90% here)",
                  f"{100 * fr['broken_fraction_normal'] / max(broken_total(fr), 1e-30):.0f}% normal",
                  fr["broken_fraction_normal"] >= 0.9 * broken_total(fr))
        im = nearest(1.1)
        fm = frag[w][im]
        statement("3.4", "the median aggregate: 35 initially, 31 at 1.10 MPa, 27 at 3.40 MPa (±3 here)",
                  f"{fr['median_size_initial']:.0f} / {fm['median_size']:.0f} ({PRESSURES[im]} MPa) / "
                  f"{fr['median_size']:.0f}",
                  abs(fr["median_size_initial"] - 35) <= 3 and abs(fm["median_size"] - 31) <= 3
                  and abs(fr["median_size"] - 27) <= 3, CAUSE["breakage"])
        statement("3.4", "single particles: 0% initially, 6% at 1.10 MPa, 10% at 3.40 MPa (±3% here)",
                  f"{100 * fm['single_fraction']:.1f}% / {100 * fr['single_fraction']:.1f}%",
                  abs(100 * fm["single_fraction"] - 6) <= 3 and abs(100 * fr["single_fraction"] - 10) <= 3,
                  CAUSE["breakage"])
print()
for name, caption in figures:
    print(f"![{caption}]({name})\n\n{caption}\n")
