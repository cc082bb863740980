# The authors' published scene: rest 1,000 steps, compress at 0.5 m/s for 180,000 steps, then
# drag 1e-11 N s/m and release at 0.5 m/s for 300,000 steps. Four cases: the example's default
# non-bonded model (dry: no adhesion table) and its commented-out variant (wet: capillary +
# solvation), each with our physics (dry_*, wet_*) and with the authors' code's conventions
# (authors_dry_*, authors_wet_*; scene key authors.conventions = all, see dem-run --list-effects).
#   make BIN=../../build            all four; tables in out/*.tsv, a summary at the end
#   make BIN=../../build compress   only the compressions (what the test checks)
BIN ?= ../../build
OUT ?= out
DEM = $(BIN)/dem-run run
CASES = dry wet authors_dry authors_wet
EFFECTS_dry = hertz,damping,sliding,rolling,bridges,walls
EFFECTS_wet = capillary,solvation,$(EFFECTS_dry)
EFFECTS_authors_dry = $(EFFECTS_dry)
EFFECTS_authors_wet = $(EFFECTS_wet)
CONVENTIONS_dry = none
CONVENTIONS_wet = none
CONVENTIONS_authors_dry = all
CONVENTIONS_authors_wet = all
SCENE = --config scene.ini --authors.conventions $(CONVENTIONS_$*)

all: $(CASES:%=$(OUT)/%_release.h5)
	@for v in $(CASES); do \
	  echo "$$v: top-wall position (nm), force on it (nN), intact bridges, during compression:"; \
	  awk -F'\t' 'NR > 1 && NR % 40 == 2 {printf "  %7.2f %10.4g %3d\n", $$7 * 1e9, $$10 * 1e9, $$15}' $(OUT)/$${v}_compress.tsv; \
	  awk -F'\t' 'NR > 1 && $$10 > f {f = $$10; s = $$1; z = $$7} END {printf "  peak %.2f nN at step %d, wall %.2f nm\n", f * 1e9, s, z * 1e9}' $(OUT)/$${v}_compress.tsv; \
	  tail -n 1 $(OUT)/$${v}_release.tsv | awk -F'\t' '{printf "  after release: %d intact bridges\n", $$15}'; done

compress: $(CASES:%=$(OUT)/%_compress.h5)

$(OUT)/start.h5: aggregate31.csv
	@mkdir -p $(OUT)
	$(BIN)/convert $< --columns id,aggregate,x,y,z,d,skip,skip --radius-shift -0.075e-9 -o $@

$(OUT)/%_rest.h5: $(OUT)/start.h5 scene.ini
	$(DEM) $< $(SCENE) --effects $(EFFECTS_$*) --steps 1000 -q -o $@

$(OUT)/%_compress.h5: $(OUT)/%_rest.h5
	$(DEM) $< $(SCENE) --effects $(EFFECTS_$*) --walls.lower 0 --walls.upper 0 --walls.upper_velocity -0.5 --steps 180000 \
	  --observe-every 500 --table $(OUT)/$*_compress.tsv -q -o $@

$(OUT)/%_release.h5: $(OUT)/%_compress.h5
	$(DEM) $< $(SCENE) --effects $(EFFECTS_$*),drag --drag.c 1e-11 --walls.lower 0 --walls.upper 0 \
	  --walls.upper_velocity 0.5 --steps 300000 --observe-every 2000 --table $(OUT)/$*_release.tsv -q -o $@

clean:
	rm -rf $(OUT)
.PHONY: all compress clean
.SECONDARY:
