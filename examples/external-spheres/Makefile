# Your own data through the analysers: a text sphere list written by another code (x y z r in
# nm, box 200 x 200 nm periodic in x and y) converted to a film file, then porosity and pore
# sizes. For another code's H5MD (e.g. LAMMPS dump h5md) skip `convert` and give the file to
# porosity/psd directly, with --group, --frame and --radius as needed.
#   make -C examples/external-spheres BIN=$PWD/build
BIN ?= ../../build
OUT ?= out

all: $(OUT)/porosity.json $(OUT)/psd.json
	@cat $(OUT)/porosity.json $(OUT)/psd.json

$(OUT)/spheres.h5: spheres.txt
	@mkdir -p $(OUT)
	$(BIN)/convert $< --length-unit nm --box 200,200,150 -q -o $@

$(OUT)/porosity.json: $(OUT)/spheres.h5
	$(BIN)/porosity $< --region all --target-error 1e-3 --json -q > $@.tmp && mv $@.tmp $@

$(OUT)/psd.json: $(OUT)/spheres.h5
	$(BIN)/psd $< --region all --tolerance 0.01 --json -q > $@.tmp && mv $@.tmp $@

clean:
	rm -rf $(OUT)
.PHONY: all clean
.DELETE_ON_ERROR:
