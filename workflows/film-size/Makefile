# Film size as an accuracy knob: the same protocol on films of several areal densities (a thicker
# film at a fixed box) and several box widths (a wider film at a fixed density), several seeds
# each: porosity after release (whole film and bulk) and d50 (Q2) for elastic bridges of 15 GPa, the
# broken-bridge fraction for 4.2 GPa, at 0.4 and 3.4 MPa, and the time of every run. Summary (with
# the smallest film each quantity has converged at) in OUT/summary.md.
#   make -C workflows/film-size BIN=$PWD/build -j2
#   make -C workflows/film-size BIN=$PWD/build DENSITIES="12500 37500" WIDTHS=250 SEEDS="1 2"
# A case is DENSITY_WIDTH_SEED_MODEL: primaries per um^2, box width (nm), seed, and the model: a
# bridge strength (15, 4.2: ../paper/scenes/elasticM.ini) or single (single primaries, no bridges).
BIN ?= ../../build
OUT ?= out
DENSITIES ?= 12500 37500 75000 150000
WIDTHS ?= 250 400 600
# The widths are run at this density, the densities at the first width.
WIDTH_DENSITY ?= 37500
SEEDS ?= 1 2 3
PRESSURES ?= 0.4 3.4
MODELS ?= 15 4.2
# The models whose released films get a pore size distribution (it takes longest of the analyses).
PSD_MODELS ?= 15
# Extra deposit options (e.g. another aggregate size distribution, as bench/film_height.py tries).
DEPOSIT_ARGS ?=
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
part = $(word $(1),$(subst _, ,$(2)))
# Every stage's start and end (s since the epoch) go to TARGET.time; the summary adds them up.
# The TERM/INT trap makes a stopped stage record its end too (dash runs the EXIT trap only on exit).
TIMED = echo start $$(date +%s.%N) >> $@.time; trap 'echo end $$(date +%s.%N) >> $@.time' EXIT; \
  trap 'exit 143' TERM INT;
comma := ,
TARGETS = $(subst $(eval) ,$(comma),$(foreach p,$(PRESSURES),$(p)e6))
LAST = $(lastword $(PRESSURES))
FIRST_WIDTH = $(firstword $(WIDTHS))

FILMS = $(sort $(foreach d,$(DENSITIES),$(foreach s,$(SEEDS),$(d)_$(FIRST_WIDTH)_$(s))) \
  $(foreach w,$(WIDTHS),$(foreach s,$(SEEDS),$(WIDTH_DENSITY)_$(w)_$(s))))
CASES = $(foreach f,$(FILMS),$(foreach m,$(MODELS),$(f)_$(m)))
RELEASED = $(foreach c,$(CASES),$(foreach p,$(PRESSURES),$(OUT)/release_$(c)_$(p)))
# Fragments need bridges: every model but single primaries.
RESULTS = $(foreach r,$(RELEASED),$(r)_all.json $(r)_bulk.json) \
  $(foreach c,$(filter-out %_single,$(CASES)),$(foreach p,$(PRESSURES),$(OUT)/release_$(c)_$(p)_fragments.h5)) \
  $(foreach m,$(PSD_MODELS),$(foreach r,$(filter %_$(m)_$(firstword $(PRESSURES)) %_$(m)_$(LAST),$(RELEASED)),$(r)_psd.h5))
scene = $(PAPER)/$(if $(filter single,$(1)),single,elastic$(1)).ini

all: $(OUT)/summary.md
	@cat $<

# Every result without the summary (for workflows that summarise several runs of this one).
results: $(RESULTS)

# N = density x width^2 (the box is periodic in x and y).
$(OUT)/film_%.h5:
	@mkdir -p $(OUT)
	$(TIMED) $(BIN)/deposit --primaries $$(( $(call part,1,$*) * $(call part,2,$*) * $(call part,2,$*) / 1000000 )) \
	  --box $(call part,2,$*)e-9,$(call part,2,$*)e-9 --seed $(call part,3,$*) $(DEPOSIT_ARGS) $(Q) -o $@

.SECONDEXPANSION:
$(OUT)/eq_%.h5: $(OUT)/film_$$(call part,1,$$*)_$$(call part,2,$$*)_$$(call part,3,$$*).h5
	$(TIMED) $(STAGE) equilibrate $< --config $(call scene,$(call part,4,$*)) \
	  --max-time $(EQ_MAX_TIME) $(RESUME) -o $@

$(OUT)/compact_%.stamp: $(OUT)/eq_%.h5
	$(TIMED) $(STAGE) compact $< --config $(call scene,$(call part,4,$*)) \
	  --target-pressure $(TARGETS) \
	  $(if $(wildcard $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5),--resume $(OUT)/compact_$*_$(LAST).h5.checkpoint.h5) \
	  -o '$(OUT)/compact_$*_{p}.h5'
	touch $@

$(OUT)/compact_%.h5: $(OUT)/compact_$$(call part,1,$$*)_$$(call part,2,$$*)_$$(call part,3,$$*)_$$(call part,4,$$*).stamp
	@test -f $@

$(OUT)/release_%.h5: $(OUT)/compact_%.h5
	$(TIMED) $(STAGE) release $< --config $(call scene,$(call part,4,$*)) $(RESUME) -o $@

$(OUT)/%_all.json: $(OUT)/%.h5
	$(BIN)/porosity $< --region all --target-error 1e-3 --json $(Q) > $@.tmp && mv $@.tmp $@

# A film without a bulk region is recorded as such (the summary says so), not a failure.
$(OUT)/%_bulk.json: $(OUT)/%.h5
	if $(BIN)/porosity $< --region bulk --target-error 1e-3 --json $(Q) > $@.tmp 2> $@.err; \
	then mv $@.tmp $@; else echo '{"refused": true}' > $@; rm -f $@.tmp; fi; rm -f $@.err

$(OUT)/%_psd.h5: $(OUT)/%.h5
	$(BIN)/psd $< --region bulk --tolerance 0.01 --min-points 2000 $(Q) -o $@ > /dev/null 2>&1 || \
	  $(BIN)/psd $< --region all --tolerance 0.01 --min-points 2000 $(Q) -o $@ > /dev/null

$(OUT)/%_fragments.h5: $(OUT)/%.h5
	$(BIN)/fragments $< $(Q) -o $@ > /dev/null

# Rewritten on every call (it takes a second): the films it covers are the call's variables, and a
# result missing for a newly named film must be made even when an older summary exists.
$(OUT)/summary.md: summary.py $(RESULTS) FORCE
	$(PYTHON) summary.py $(OUT) --films "$(FILMS)" --pressures "$(PRESSURES)" \
	  --settings "wall $(WALL_SPEED) m/s, release $(RELEASE_HEIGHT) m, steady $(STEADY_TIME) s, $(THREADS) thread(s) per run" \
	  > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all results clean FORCE
.DELETE_ON_ERROR:
.SECONDARY:
