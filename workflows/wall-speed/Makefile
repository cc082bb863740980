# Wall speed on films with a bulk: the film-size protocol (37,500 primaries per um^2 in a 250 nm
# box, three seeds) with the wall at each speed, for elastic bridges of 15 and 4.2 GPa and single
# primaries, released from 0.4 and 3.4 MPa; every quantity of the paper report (whole-film and
# bulk porosity, d50 of Q2 and of the volume-weighted distribution, bridges broken by mode, the
# median aggregate and the single primaries) against the speed, with the time of each chain.
# Summary in OUT/summary.md; each speed's films in OUT/SPEED (workflows/film-size's names).
#   make -C workflows/wall-speed BIN=$PWD/build -j2
# The 0.5 m/s chains take the longest (about 50 minutes each on one core here): the stages
# checkpoint every CHECKPOINT_EVERY steps and the same command resumes them.
BIN ?= ../../build
OUT ?= out
SPEEDS ?= 0.5 1 2 5 10
SEEDS ?= 1 2 3
MODELS ?= 15 4.2 single
DENSITY ?= 37500
WIDTH ?= 250
PRESSURES ?= 0.4 3.4
CHECKPOINT_EVERY ?= 200000
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
FILMS = ../film-size
# Seed by seed, each seed at every speed: a partial run has the whole speed axis for its seeds.
RUNS = $(foreach s,$(SEEDS),$(foreach v,$(SPEEDS),$(OUT)/done_$(v)_$(s)))
part = $(word $(1),$(subst _, ,$(2)))

all: $(OUT)/summary.md
	@cat $<

# One speed and seed: the film-size workflow's results (it resumes what it has).
$(OUT)/done_%: FORCE
	@mkdir -p $(OUT)
	$(MAKE) -C $(FILMS) results BIN=$(abspath $(BIN)) OUT=$(abspath $(OUT))/$(call part,1,$*) \
	  WALL_SPEED=$(call part,1,$*) SEEDS=$(call part,2,$*) DENSITIES=$(DENSITY) WIDTHS=$(WIDTH) \
	  MODELS="$(MODELS)" PSD_MODELS="$(MODELS)" PRESSURES="$(PRESSURES)" \
	  CHECKPOINT_EVERY=$(CHECKPOINT_EVERY)

# summary.json: the same numbers for workflows/paper (its wall_speed.json is a copy, with the
# tools' commit in SOURCE).
SOURCE ?= make -C workflows/wall-speed, tools in $(abspath $(BIN))
$(OUT)/summary.md: summary.py $(RUNS) FORCE
	$(PYTHON) summary.py $(OUT) --speeds "$(SPEEDS)" --seeds "$(SEEDS)" --models "$(MODELS)" \
	  --film $(DENSITY)_$(WIDTH) --pressures "$(PRESSURES)" --json $(OUT)/summary.json \
	  --source "$(SOURCE)" > $@.tmp && mv $@.tmp $@

# The table from whatever has finished so far (no runs started).
summary:
	$(PYTHON) summary.py $(OUT) --speeds "$(SPEEDS)" --seeds "$(SEEDS)" --models "$(MODELS)" \
	  --film $(DENSITY)_$(WIDTH) --pressures "$(PRESSURES)"

.PHONY: all summary FORCE
