"""Writes the demo report (Markdown) from the JSON results and the squeeze table in OUT."""
import csv
import json
import os
import sys

out = sys.argv[1]


def load(name):
    with open(os.path.join(out, name)) as f:
        return json.load(f)


film, squeezed = load("film_porosity.json"), load("squeezed_porosity.json")
psd0, psd1 = load("film_psd.json"), load("squeezed_psd.json")
frag = load("squeezed_fragments.json")
with open(os.path.join(out, "squeeze.tsv")) as f:
    rows = list(csv.DictReader(f, delimiter="\t"))
last = rows[-1]
print("# filmdem demo report\n")
print("A small deposited film squeezed between walls by `dem-run run` (fast wall: see the README).\n")
print("| quantity | deposited | squeezed |\n|---|---|---|")
print(f"| porosity (whole film) | {film['porosity']:.4f} +- {film['standard_error']:.1e} | "
      f"{squeezed['porosity']:.4f} +- {squeezed['standard_error']:.1e} |")
print(f"| film height (nm) | {film['film_height'] * 1e9:.1f} | {squeezed['film_height'] * 1e9:.1f} |")
for k in ["d25", "d50", "d75"]:
    print(f"| pore {k} (nm, Q2) | {psd0[k] * 1e9:.1f} | {psd1[k] * 1e9:.1f} |")
print(f"\nEnd of the squeeze: wall gap {float(last['wall_gap']) * 1e9:.1f} nm, "
      f"pressure on the upper wall {float(last['pressure_upper']) * 1e-6:.3f} MPa.\n")
print(f"Bridges: {int(frag['bridges_initial'])} created, {int(frag['bridges_broken_normal'])} broken in "
      f"normal and {int(frag['bridges_broken_tangential'])} in tangential mode; median aggregate "
      f"{frag['median_size_initial']:.0f} -> {frag['median_size']:.0f} primaries, single primaries "
      f"{100 * frag['single_fraction']:.1f}% of the aggregates.")
