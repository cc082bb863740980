# The compaction study of the paper (Laube et al.): one deposited film, four model variants
# (elastic bridges 15 and 4.2 GPa, rigid aggregates, single primaries), six target pressures
# (ascending), each variant compacted once with a branch at every pressure, each branch released;
# porosity, pore sizes and fragmentation of every released film; a report with the analogues of
# the paper's figures.
#
# Make variables scale it. The default (12,000 primaries in 400 x 400 nm, bulk region) took 44
# min with -j2 on the 2-core development machine (docs/reproduction/report.md); SCALE=medium
# (6,000 primaries in 400 x 400 nm) 34.5 min, SCALE=small (2,344 primaries in 250 x 250 nm) 16.2
# min, SCALE=quick (2,000 primaries in 400 x 400 nm, no bulk) 16.4 min; SCALE=paper-density
# (24,000 primaries in 400 x 400 nm, the paper's areal density) 4.2 hours
# (docs/reproduction/paper-density/report.md):
#   make -C workflows/paper BIN=$PWD/build -j2
# The paper's scale, unchanged, on a bigger machine (weeks of CPU time; see docs/performance.md):
#   make -C workflows/paper BIN=... PRIMARIES=600000 BOX=2e-6,2e-6 WALL_SPEED=0.5 \
#        EQ_MAX_TIME=5e-6 KE_WINDOW=20e-9 RELEASE_HEIGHT=250e-9 STEADY_TIME=200e-9 POROSITY_TOL=1e-4 \
#        REGION=bulk -j64
# On a cluster each dem-run stage can itself run on many ranks (the MPI build, docs/scaling.md):
#   make -C workflows/paper BIN=$PWD/build DEMRUN="srun --ntasks=64 $PWD/build-mpi/dem-run" ...
# `make -j` runs the variants (and the releases) in parallel; each rule writes its target
# atomically and an interrupted stage resumes from its checkpoint, so an interrupted make resumes.
BIN ?= ../../build
OUT ?= out
# The default: 75,000 primaries per square micrometre (half the paper's areal density) in the
# 400 x 400 nm box, the width at which docs/accuracy.md's film-size tables ("Film size") find the
# bulk porosity converged: the densest of the tables' densities whose whole study runs on the
# 2-core machine within 2.5 hours. In the 250 nm box the paper's density (150,000) lowered the bulk
# porosity after 0.4 MPa by a further 0.010; in this box SCALE=paper-density (24,000 primaries)
# moved the bulk porosity after release by at most 0.006 (elastic variants; one seed).
# SCALE=medium is 37,500 per square micrometre in the same box, SCALE=small the same density in a
# 250 x 250 nm box (its bulk porosity after 0.4 MPa reads about 0.01 low, the largest aggregates
# spanning much of the box), SCALE=quick the earliest reduced film (2,000 primaries on
# 400 x 400 nm, 12,500 per square micrometre, no bulk: the whole film is analysed).
SCALE ?= default
ifeq ($(SCALE),quick)
PRIMARIES ?= 2000
BOX ?= 4e-7,4e-7
REGION ?= all
else ifeq ($(SCALE),small)
PRIMARIES ?= 2344
BOX ?= 2.5e-7,2.5e-7
else ifeq ($(SCALE),medium)
PRIMARIES ?= 6000
else ifeq ($(SCALE),paper-density)
PRIMARIES ?= 24000
else ifneq ($(SCALE),default)
$(error SCALE=$(SCALE): expected default, paper-density, medium, small or quick)
endif
PRIMARIES ?= 12000
BOX ?= 4e-7,4e-7
SEED ?= 1
VARIANTS ?= elastic15 elastic4.2 rigid single
PRESSURES ?= 0.4 1.2 1.7 2.3 2.7 3.4
WALL_SPEED ?= 5
EQ_MAX_TIME ?= 1e-7
KE_WINDOW ?= 5e-9
RELEASE_HEIGHT ?= 30e-9
STEADY_TIME ?= 10e-9
POROSITY_TOL ?= 1e-3
THREADS ?= 0
# Waiting OpenMP threads sleep instead of spinning: under make -j several tools share the cores,
# and spinning threads take them from the others (two 2-thread runs on 2 cores: 8.8 s each
# spinning, 5.0 s sleeping; alone, either way 2.6 s). See docs/performance.md.
export OMP_WAIT_POLICY ?= passive
CHECKPOINT_EVERY ?= 200000
PSD_TOL ?= 0.01
# The bulk region (flat solid-fraction profile) needs a film several aggregates thick after
# compaction; REGION=all analyses the whole film.
REGION ?= bulk
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
Q = -q --threads $(THREADS)
DEMRUN ?= $(BIN)/dem-run
STAGE = $(DEMRUN) --observe-every 500 --wall-speed $(WALL_SPEED) --ke-window $(KE_WINDOW) \
  --release-height $(RELEASE_HEIGHT) --steady-time $(STEADY_TIME) \
  --porosity-tolerance $(POROSITY_TOL) --checkpoint-every $(CHECKPOINT_EVERY) $(Q)
RESUME = $(if $(wildcard $@.checkpoint.h5),--resume $@.checkpoint.h5)
variant = $(firstword $(subst _, ,$*))

CASES = $(foreach v,$(VARIANTS),$(foreach p,$(PRESSURES),$(v)_$(p)))
# Fragmentation needs sinter bridges: the elastic variants only.
ELASTIC = $(filter elastic%,$(VARIANTS))
RESULTS = $(foreach c,$(CASES),$(OUT)/release_$(c)_porosity.json $(OUT)/release_$(c)_psd.h5) \
  $(foreach v,$(ELASTIC),$(foreach p,$(PRESSURES),$(OUT)/release_$(v)_$(p)_fragments.h5))

all: $(OUT)/report.md
	@echo "paper: report in $(abspath $(OUT)/report.md)"

$(OUT)/film.h5:
	@mkdir -p $(OUT)
	$(BIN)/deposit --primaries $(PRIMARIES) --box $(BOX) --seed $(SEED) $(Q) -o $@

$(OUT)/film_porosity.json: $(OUT)/film.h5
	$(BIN)/porosity $< --region $(REGION) --target-error 1e-3 --json $(Q) > $@.tmp && mv $@.tmp $@

$(OUT)/eq_%.h5: $(OUT)/film.h5 scenes/%.ini
	$(STAGE) equilibrate $< --config scenes/$*.ini --max-time $(EQ_MAX_TIME) $(RESUME) -o $@

# One descent per variant, branched at every pressure (dem-run compact with several targets writes
# compact_VARIANT_PRESSURE.h5 as it passes each); its checkpoint is the last branch's.
comma := ,
TARGETS = $(subst $(eval) ,$(comma),$(foreach p,$(PRESSURES),$(p)e6))
LAST = $(lastword $(PRESSURES))
$(OUT)/compact_%.stamp: $(OUT)/eq_%.h5
	$(STAGE) compact $< --config scenes/$*.ini --target-pressure $(TARGETS) \
	  $(if $(wildcard $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5),--resume $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5) \
	  -o '$(OUT)/compact_$*_{p}.h5'
	touch $@

.SECONDEXPANSION:
$(OUT)/compact_%.h5: $(OUT)/compact_$$(firstword $$(subst _, ,$$*)).stamp
	@test -f $@

$(OUT)/release_%.h5: $(OUT)/compact_%.h5
	$(STAGE) release $< --config scenes/$(variant).ini $(RESUME) -o $@

# A released film without a bulk region (with REGION=bulk: the single-primary variant, which
# compacts to a layer thinner than the bulk rule needs on the default film) is analysed whole; the
# output records its region and the report marks the row. Any other error stops the rule.
ANALYSE = $(1) > $@.tmp 2> $@.err || { grep -q "no bulk region" $@.err && \
  echo "$(notdir $<): no bulk region, analysed whole" >&2 && $(subst --region $(REGION),--region all,$(1)) > $@.tmp; } || \
  { cat $@.err >&2; rm -f $@.err; exit 1; }; rm -f $@.err
$(OUT)/%_porosity.json: $(OUT)/%.h5
	$(call ANALYSE,$(BIN)/porosity $< --region $(REGION) --target-error 1e-3 --json $(Q)) && mv $@.tmp $@

$(OUT)/%_psd.h5: $(OUT)/%.h5
	$(call ANALYSE,$(BIN)/psd $< --region $(REGION) --tolerance $(PSD_TOL) --min-points 2000 $(Q) -o $@) && rm -f $@.tmp

$(OUT)/%_fragments.h5: $(OUT)/%.h5
	$(BIN)/fragments $< $(Q) -o $@ > /dev/null

# The wall-speed study's numbers (workflows/wall-speed; docs/accuracy.md): the report states, beside
# each row it covers, what the paper's 0.5 m/s changes against WALL_SPEED (WALL_CORRECTIONS=
# leaves the column out).
WALL_CORRECTIONS ?= wall_speed.json
$(OUT)/report.md: report.py $(OUT)/film_porosity.json $(RESULTS) $(WALL_CORRECTIONS)
	$(PYTHON) report.py $(OUT) --variants "$(VARIANTS)" --pressures "$(PRESSURES)" --region $(REGION) \
	  --wall-speed $(WALL_SPEED) $(if $(WALL_CORRECTIONS),--wall-corrections $(WALL_CORRECTIONS)) \
	  --settings "$(PRIMARIES) primaries, box $(BOX) m, wall $(WALL_SPEED) m/s, equilibration at most $(EQ_MAX_TIME) s (window $(KE_WINDOW) s), release $(RELEASE_HEIGHT) m, steady $(STEADY_TIME) s within $(POROSITY_TOL)" \
	  > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.DELETE_ON_ERROR:
.SECONDARY:
