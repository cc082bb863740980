# Regenerates docs/accuracy.md: error against time for every accuracy knob of the analysers
# (Monte Carlo samples, psd tolerance and cut-off), the engine (table resolution, class width, time step,
# skin), the protocol (wall speed, time step, skin, table points -> porosity after release), the
# wall speed on films with a bulk (every quantity of the report) and the film size (areal density,
# box width). About 75 minutes on 2 cores without the film size, which
# takes hours more; each table is a target, so an interrupted make resumes.
#   make -C workflows/accuracy BIN=$PWD/build            # writes out/accuracy.md
#   make -C workflows/accuracy BIN=$PWD/build install    # ... and copies it to docs/accuracy.md
BIN ?= ../../build
OUT ?= out
ROOT = ../..
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)

all: $(OUT)/accuracy.md

$(OUT)/analysers.md:
	@mkdir -p $(OUT)
	bash $(ROOT)/bench/accuracy.sh $(BIN) > $@.tmp && mv $@.tmp $@

# The psd cut-off on released films with a bulk (the demo's films, three seeds; about 40 min).
$(OUT)/psd-cutoff.md:
	@mkdir -p $(OUT)
	bash $(ROOT)/bench/psd_cutoff.sh $(BIN) "1 2 3" $(abspath $(OUT))/psd-cutoff > $@.tmp && mv $@.tmp $@

$(OUT)/film20k.h5:
	@mkdir -p $(OUT)
	$(BIN)/deposit --primaries 20000 --box 4e-7,4e-7 --seed 5 -q -o $@

$(OUT)/engine.md: $(OUT)/film20k.h5
	$(BIN)/bench/bench_accuracy $< > $@.tmp && mv $@.tmp $@

$(OUT)/protocol.md:
	@mkdir -p $(OUT)
	$(PYTHON) $(ROOT)/bench/protocol_accuracy.py $(BIN) --threads 1 --seeds 3 > $@.tmp && mv $@.tmp $@

# Film size (workflows/film-size, resumable; hours to more than a day: its variables pass through,
# e.g. FILM_SIZE_ARGS='DENSITIES="12500 37500" WIDTHS=250').
FILM_SIZE_ARGS ?=
$(OUT)/film-size/summary.md:
	$(MAKE) -C ../film-size BIN=$(abspath $(BIN)) OUT=$(abspath $(OUT))/film-size -j2 $(FILM_SIZE_ARGS)

# Wall speed on films with a bulk (workflows/wall-speed, resumable; the 0.5 m/s chains take the
# longest).
$(OUT)/wall-speed/summary.md:
	$(MAKE) -C ../wall-speed BIN=$(abspath $(BIN)) OUT=$(abspath $(OUT))/wall-speed -j2

$(OUT)/accuracy.md: assemble.py $(OUT)/analysers.md $(OUT)/psd-cutoff.md $(OUT)/engine.md $(OUT)/protocol.md \
  $(OUT)/wall-speed/summary.md $(OUT)/film-size/summary.md $(wildcard notes/*.md)
	$(PYTHON) assemble.py $(OUT) > $@.tmp && mv $@.tmp $@

install: $(OUT)/accuracy.md
	cp $< $(ROOT)/docs/accuracy.md

clean:
	rm -rf $(OUT)
.PHONY: all install clean
.DELETE_ON_ERROR:
