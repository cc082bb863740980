# The authors' published scene: rest 1,000 steps, compress at 0.5 m/s for 180,000 steps, then
# drag 1e-11 N s/m and release at 0.5 m/s for 300,000 steps. Two variants: the example's default
# (no adhesion table) and the commented-out variant with capillary + solvation on.
#   make BIN=../../build            both variants; tables in out/*.tsv
BIN ?= ../../build
OUT ?= out
DEM = $(BIN)/dem-run run
EFFECTS_dry = hertz,damping,sliding,rolling,bridges,walls
EFFECTS_wet = capillary,solvation,hertz,damping,sliding,rolling,bridges,walls

all: $(OUT)/dry_release.h5 $(OUT)/wet_release.h5
	@for v in dry wet; do \
	  echo "$$v: top-wall position (nm), force on it (nN), intact bridges, during compression:"; \
	  awk -F'\t' 'NR > 1 && NR % 10 == 2 {printf "  %7.2f %10.4g %3d\n", $$7 * 1e9, $$10 * 1e9, $$15}' $(OUT)/$${v}_compress.tsv; \
	  tail -n 1 $(OUT)/$${v}_release.tsv | awk -F'\t' '{printf "  after release: %d intact bridges\n", $$15}'; done

$(OUT)/start.h5: aggregate31.csv
	@mkdir -p $(OUT)
	$(BIN)/convert $< --columns id,aggregate,x,y,z,d,skip,skip --radius-shift -0.075e-9 -o $@

$(OUT)/%_rest.h5: $(OUT)/start.h5 scene.ini
	$(DEM) $< --config scene.ini --effects $(EFFECTS_$*) --steps 1000 -q -o $@

$(OUT)/%_compress.h5: $(OUT)/%_rest.h5
	$(DEM) $< --config scene.ini --effects $(EFFECTS_$*) --walls.lower 0 --walls.upper 0 \
	  --walls.upper_velocity -0.5 --steps 180000 --observe-every 2000 --table $(OUT)/$*_compress.tsv -q -o $@

$(OUT)/%_release.h5: $(OUT)/%_compress.h5
	$(DEM) $< --config scene.ini --effects $(EFFECTS_$*),drag --drag.c 1e-11 --walls.lower 0 --walls.upper 0 \
	  --walls.upper_velocity 0.5 --steps 300000 --observe-every 2000 --table $(OUT)/$*_release.tsv -q -o $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.SECONDARY:
