# filmdem demo: generate aggregates, deposit a small film, analyse it, squeeze it between walls,
# analyse again. Every rule writes its target atomically (the tools write then rename), so an
# interrupted make resumes. Faster-than-paper settings: a small film and a fast wall (see README).
#   make -C workflows/demo BIN=build            # about a minute on 2 cores
#   make -C workflows/demo PRIMARIES=600 STEPS=2000   # the CTest size
BIN ?= ../../build
OUT ?= out
PRIMARIES ?= 3000
BOX ?= 6e-7,6e-7
SEED ?= 1
WALL_SPEED ?= -20
STEPS ?= 12000
THREADS ?= 0
PSD_TOL ?= 0.01
Q = -q --threads $(THREADS)

all: $(OUT)/report.md
	@echo "demo: report in $(abspath $(OUT)/report.md)"

$(OUT)/lib.h5:
	@mkdir -p $(OUT)
	$(BIN)/gen-aggregates --primaries $(PRIMARIES) --seed $(SEED) $(Q) -o $@

$(OUT)/film.h5: $(OUT)/lib.h5
	$(BIN)/deposit $< --primaries $(PRIMARIES) --box $(BOX) --seed $(SEED) $(Q) -o $@

$(OUT)/squeezed.h5: $(OUT)/film.h5 scene.ini
	$(BIN)/dem-run run $< --config scene.ini --walls.upper_velocity $(WALL_SPEED) --steps $(STEPS) \
	  --observe-every 500 --table $(OUT)/squeeze.tsv $(Q) -o $@

$(OUT)/%_porosity.json: $(OUT)/%.h5
	$(BIN)/porosity $< --region all --target-error 1e-3 --json $(Q) > $@.tmp && mv $@.tmp $@

$(OUT)/%_psd.json: $(OUT)/%.h5
	$(BIN)/psd $< --region all --tolerance $(PSD_TOL) --min-points 2000 --json $(Q) > $@.tmp && mv $@.tmp $@

$(OUT)/squeezed_fragments.json: $(OUT)/squeezed.h5
	$(BIN)/fragments $< --json $(Q) > $@.tmp && mv $@.tmp $@

$(OUT)/report.md: summarize.py $(OUT)/film_porosity.json $(OUT)/film_psd.json \
    $(OUT)/squeezed_porosity.json $(OUT)/squeezed_psd.json $(OUT)/squeezed_fragments.json
	python3 summarize.py $(OUT) > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.DELETE_ON_ERROR:
