# Does the authors' code's bridge defect matter for the paper's films? The same deposited films
# compacted with our physics and with the authors' conventions (authors.conventions = all):
# elastic bridges 15 GPa (porosity after release, whole film and bulk; d50 of Q2) and 4.2 GPa
# (broken bridges), at 0.4 and 3.4 MPa, several seeds. Summary in OUT/summary.md.
#   make -C workflows/conventions BIN=$PWD/build -j2
# Defaults: 2,344 primaries in a 250 x 250 nm box (37,500 per square micrometre), 3 seeds, the
# paper workflow's reduced protocol (wall 5 m/s, release 30 nm, steady 10 ns).
BIN ?= ../../build
OUT ?= out
PRIMARIES ?= 2344
BOX ?= 2.5e-7,2.5e-7
SEEDS ?= 1 2 3
PRESSURES ?= 0.4 3.4
WALL_SPEED ?= 5
EQ_MAX_TIME ?= 1e-7
KE_WINDOW ?= 5e-9
RELEASE_HEIGHT ?= 30e-9
STEADY_TIME ?= 10e-9
POROSITY_TOL ?= 1e-3
THREADS ?= 1
CHECKPOINT_EVERY ?= 200000
export OMP_WAIT_POLICY ?= passive
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
PAPER = ../paper/scenes
Q = -q --threads $(THREADS)
STAGE = $(BIN)/dem-run --observe-every 500 --wall-speed $(WALL_SPEED) --ke-window $(KE_WINDOW) \
  --release-height $(RELEASE_HEIGHT) --steady-time $(STEADY_TIME) \
  --porosity-tolerance $(POROSITY_TOL) --checkpoint-every $(CHECKPOINT_EVERY) $(Q)
RESUME = $(if $(wildcard $@.checkpoint.h5),--resume $@.checkpoint.h5)
# A case: SEED_STRENGTH_PHYSICS, e.g. 1_15_ours, 2_4.2_authors.
part = $(word $(1),$(subst _, ,$(2)))
scene = --config $(PAPER)/elastic$(call part,2,$(1)).ini \
  --authors.conventions $(if $(filter authors,$(call part,3,$(1))),all,none)

CASES = $(foreach s,$(SEEDS),$(foreach g,15 4.2,$(foreach c,ours authors,$(s)_$(g)_$(c))))
RELEASED = $(foreach c,$(CASES),$(foreach p,$(PRESSURES),$(OUT)/release_$(c)_$(p)))
RESULTS = $(foreach r,$(RELEASED),$(r)_all.json $(r)_bulk.json $(r)_fragments.h5) \
  $(foreach s,$(SEEDS),$(foreach c,ours authors,$(foreach p,$(PRESSURES),$(OUT)/release_$(s)_15_$(c)_$(p)_psd.h5)))

all: $(OUT)/summary.md
	@cat $<

$(OUT)/film_%.h5:
	@mkdir -p $(OUT)
	$(BIN)/deposit --primaries $(PRIMARIES) --box $(BOX) --seed $* $(Q) -o $@

.SECONDEXPANSION:
$(OUT)/eq_%.h5: $(OUT)/film_$$(call part,1,$$*).h5
	$(STAGE) equilibrate $< $(call scene,$*) --max-time $(EQ_MAX_TIME) $(RESUME) -o $@

# One descent per case, branched at every pressure (listed ascending).
comma := ,
TARGETS = $(subst $(eval) ,$(comma),$(foreach p,$(PRESSURES),$(p)e6))
LAST = $(lastword $(PRESSURES))
$(OUT)/compact_%.stamp: $(OUT)/eq_%.h5
	$(STAGE) compact $< $(call scene,$*) --target-pressure $(TARGETS) \
	  $(if $(wildcard $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5),--resume $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5) \
	  -o '$(OUT)/compact_$*_{p}.h5'
	touch $@

$(OUT)/compact_%.h5: $(OUT)/compact_$$(call part,1,$$*)_$$(call part,2,$$*)_$$(call part,3,$$*).stamp
	@test -f $@

$(OUT)/release_%.h5: $(OUT)/compact_%.h5
	$(STAGE) release $< $(call scene,$*) $(RESUME) -o $@

$(OUT)/%_all.json: $(OUT)/%.h5
	$(BIN)/porosity $< --region all --target-error 1e-3 --json $(Q) > $@.tmp && mv $@.tmp $@

# A film too thin for a bulk region is recorded as such (the summary says so), not a failure.
$(OUT)/%_bulk.json: $(OUT)/%.h5
	if $(BIN)/porosity $< --region bulk --target-error 1e-3 --json $(Q) > $@.tmp 2> $@.err; \
	then mv $@.tmp $@; else echo '{"refused": true}' > $@; rm -f $@.tmp; fi; rm -f $@.err

$(OUT)/%_psd.h5: $(OUT)/%.h5
	$(BIN)/psd $< --region bulk --tolerance 0.01 --min-points 2000 $(Q) -o $@ > /dev/null 2>&1 || \
	  $(BIN)/psd $< --region all --tolerance 0.01 --min-points 2000 $(Q) -o $@ > /dev/null

$(OUT)/%_fragments.h5: $(OUT)/%.h5
	$(BIN)/fragments $< $(Q) -o $@ > /dev/null

$(OUT)/summary.md: summary.py $(RESULTS)
	$(PYTHON) summary.py $(OUT) --seeds "$(SEEDS)" --pressures "$(PRESSURES)" \
	  --settings "$(PRIMARIES) primaries, box $(BOX) m, wall $(WALL_SPEED) m/s, release $(RELEASE_HEIGHT) m, steady $(STEADY_TIME) s" \
	  > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.DELETE_ON_ERROR:
.SECONDARY:
