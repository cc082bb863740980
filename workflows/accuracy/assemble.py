"""Assembles docs/accuracy.md from the generated tables in OUT and the prose in notes/."""
import os
import sys

out = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))


def note(name):
    with open(os.path.join(here, "notes", name)) as f:
        return f.read().strip() + "\n\n"


def generated(name):
    with open(os.path.join(out, name)) as f:
        return f.read().strip() + "\n\n"


analysers = generated("analysers.md")
cut = analysers.index("## psd")
sys.stdout.write(note("00-intro.md"))
sys.stdout.write(analysers[:cut].strip() + "\n\n" + note("10-porosity.md"))
sys.stdout.write(analysers[cut:].strip() + "\n\n" + note("20-psd.md"))
sys.stdout.write("## psd: the cut-off --d-min against both reported distributions\n\nCommand: "
                 "`bench/psd_cutoff.sh build`.\n\n" + generated("psd-cutoff.md") +
                 note("25-psd-cutoff.md"))
# Measured on the same films by bench/psd_causes.sh, psd_primary_sizes.sh and breakage_causes.sh
# (their tables are in the notes, with the commands).
sys.stdout.write(note("26-psd-causes.md") + note("27-breakage.md"))
sys.stdout.write("## dem-run: adhesion table resolution and class width; time step; neighbour skin\n\n")
sys.stdout.write(generated("engine.md") + note("30-engine.md"))
sys.stdout.write("## The protocol: wall speed, time step, skin and table points against the porosity "
                 "after release\n\nCommand: `bench/protocol_accuracy.py build --threads 1 --seeds 3`.\n\n")
sys.stdout.write(generated("protocol.md") + note("40-protocol.md"))
wall_speed = generated(os.path.join("wall-speed", "summary.md"))
wall_speed = wall_speed.split("\n", 1)[1].lstrip()  # its own title gives way to the section's
sys.stdout.write("## Wall speed on films with a bulk\n\nCommand: `make -C workflows/wall-speed "
                 "BIN=$PWD/build -j2` (resumable; about 12 hours of one-thread chains, some 6 hours with -j2 on 2 cores).\n\n")
sys.stdout.write(note("45-wall-speed.md") + wall_speed)
film_size = generated(os.path.join("film-size", "summary.md"))
film_size = film_size.split("\n", 1)[1].lstrip()  # its own title gives way to the section's
sys.stdout.write("## Film size: areal density and box width\n\nCommand: `make -C workflows/film-size "
                 "BIN=$PWD/build -j2` (subsets by `DENSITIES`, `WIDTHS`, `SEEDS`).\n\n")
sys.stdout.write(note("50-film-size.md") + film_size)
