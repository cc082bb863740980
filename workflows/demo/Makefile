# filmdem demo: generate aggregates, deposit a small film, equilibrate it, compact it once with a
# branch at each of a few pressures, release each (in parallel with make -j), analyse porosity,
# pore sizes and fragmentation, and write a report. Every rule writes its target atomically and
# a dem-run stage that was interrupted resumes from its checkpoint, so an interrupted make resumes.
# Faster-than-paper settings (small film, fast wall, short windows): see the report and
# docs/accuracy.md for what they change.
#   make -C workflows/demo BIN=$PWD/build     # ./quickstart demo: under 10 minutes on 2 cores, build included
# Two pressures and a wall at 10 m/s keep it there (the report states what the paper's 0.5 m/s
# changes, measured on films like this one: docs/accuracy.md, "Wall speed on films with a bulk");
# PRESSURES="0.4 1.2 3.4" adds one.
BIN ?= ../../build
OUT ?= out
# 37,500 primaries per square micrometre: thick enough to have a bulk after compaction.
PRIMARIES ?= 2344
BOX ?= 2.5e-7,2.5e-7
SEED ?= 1
PRESSURES ?= 0.4 3.4
WALL_SPEED ?= 10
KE_WINDOW ?= 2e-9
RELEASE_HEIGHT ?= 30e-9
STEADY_TIME ?= 10e-9
POROSITY_TOL ?= 1e-3
THREADS ?= 0
# Waiting OpenMP threads sleep instead of spinning: under make -j several tools share the cores,
# and spinning threads take them from the others (two 2-thread runs on 2 cores: 8.8 s each
# spinning, 5.0 s sleeping; alone, either way 2.6 s). See docs/performance.md.
export OMP_WAIT_POLICY ?= passive
PSD_TOL ?= 0.01
PSD_MIN ?= 2000
SCENE ?= scene.ini
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
Q = -q --threads $(THREADS)
STAGE = $(BIN)/dem-run --config $(SCENE) --observe-every 500 --wall-speed $(WALL_SPEED) \
  --release-height $(RELEASE_HEIGHT) --steady-time $(STEADY_TIME) \
  --porosity-tolerance $(POROSITY_TOL) --ke-window $(KE_WINDOW) $(Q)
# Continue an interrupted stage from its checkpoint (same command, plus --resume).
RESUME = $(if $(wildcard $@.checkpoint.h5),--resume $@.checkpoint.h5)

RELEASED = $(foreach p,$(PRESSURES),$(OUT)/release-$(p).h5)
ANALYSES = $(foreach s,film eq $(foreach p,$(PRESSURES),release-$(p)),$(OUT)/$(s)_porosity.json $(OUT)/$(s)_bulk.json $(OUT)/$(s)_psd.json) \
  $(foreach p,$(PRESSURES),$(OUT)/release-$(p)_fragments.json)

all: $(OUT)/report.md
	@echo "demo: report in $(abspath $(OUT)/report.md)"

$(OUT)/lib.h5:
	@mkdir -p $(OUT)
	$(BIN)/gen-aggregates --primaries $(PRIMARIES) --seed $(SEED) $(Q) -o $@

$(OUT)/film.h5: $(OUT)/lib.h5
	$(BIN)/deposit $< --primaries $(PRIMARIES) --box $(BOX) --seed $(SEED) $(Q) -o $@

$(OUT)/eq.h5: $(OUT)/film.h5 $(SCENE)
	$(STAGE) equilibrate $< --table $@.tsv $(RESUME) -o $@

# One descent, branched at every pressure (listed ascending): dem-run compact writes
# compact-PRESSURE.h5 as it passes each; its checkpoint is the last branch's.
comma := ,
TARGETS = $(subst $(eval) ,$(comma),$(foreach p,$(PRESSURES),$(p)e6))
LAST = $(OUT)/compact-$(lastword $(PRESSURES)).h5
$(OUT)/compact.stamp: $(OUT)/eq.h5
	$(STAGE) compact $< --target-pressure $(TARGETS) --table '$(OUT)/compact-{p}.h5.tsv' \
	  $(if $(wildcard $(LAST).checkpoint.h5),--resume $(LAST).checkpoint.h5) -o '$(OUT)/compact-{p}.h5'
	touch $@

$(OUT)/compact-%.h5: $(OUT)/compact.stamp
	@test -f $@

$(OUT)/release-%.h5: $(OUT)/compact-%.h5
	$(STAGE) release $< --table $@.tsv $(RESUME) -o $@

$(OUT)/%_porosity.json: $(OUT)/%.h5
	$(BIN)/porosity $< --region all --target-error 1e-3 --json $(Q) > $@.tmp && mv $@.tmp $@

# The bulk (where the solid-fraction profile is flat); a film too thin for one is recorded as such.
$(OUT)/%_bulk.json: $(OUT)/%.h5
	if $(BIN)/porosity $< --region bulk --target-error 1e-3 --json $(Q) > $@.tmp 2> $@.err; \
	then mv $@.tmp $@; else echo '{"refused": true}' > $@; rm -f $@.tmp; fi; rm -f $@.err

$(OUT)/%_psd.json: $(OUT)/%.h5
	$(BIN)/psd $< --region bulk --tolerance $(PSD_TOL) --min-points $(PSD_MIN) --json $(Q) > $@.tmp 2> /dev/null || \
	  $(BIN)/psd $< --region all --tolerance $(PSD_TOL) --min-points $(PSD_MIN) --json $(Q) > $@.tmp; mv $@.tmp $@

$(OUT)/%_fragments.json: $(OUT)/%.h5
	$(BIN)/fragments $< --json $(Q) > $@.tmp && mv $@.tmp $@

# The wall-speed study's numbers for films of this density and box (workflows/wall-speed): the
# report states what the paper's 0.5 m/s changes against WALL_SPEED.
WALL_STUDY ?= ../paper/wall_speed.json
$(OUT)/report.md: summarize.py $(RELEASED) $(ANALYSES)
	$(PYTHON) summarize.py $(OUT) "$(PRESSURES)" "wall $(WALL_SPEED) m/s, release $(RELEASE_HEIGHT) m, steady $(STEADY_TIME) s, KE window $(KE_WINDOW) s" $(WALL_SPEED) $(WALL_STUDY) > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.DELETE_ON_ERROR:
.SECONDARY:
