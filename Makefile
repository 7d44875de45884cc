# Entry points of the README's Quick start. Every target first installs what is missing
# (scripts/install-deps.sh), then configures and builds Release in $(BUILD).
#   make demo    build, then run the main job
#   make test    build, then run every test with ctest
#   make bench   build, then run the benchmarks in short mode (gesturecl bench --short)
#   make runtime the runtime packages only, then build the command alone (no tests, no benchmarks)
#   make install PREFIX=/usr/local   install what was built (cmake --install)
BUILD ?= build
PREFIX ?= /usr/local
JOBS ?= $(shell nproc)

.PHONY: deps configure build demo test bench runtime install clean

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job: a 10-minute synthetic corpus, prepared for training; the paper's whole
# five-stage schedule on it at the demo sizes (configs/demo.toml); the final model inspected;
# its motion generated for a synthetic take that training never saw (BVH) and for a real
# recording (LibriVox, from pocketsphinx-testdata; CSV); the run evaluated on three unseen
# synthetic minutes (whole takes through generate's path, and their windows) with its plots;
# and a page that plays the generated motion beside the unseen take's own motion with its
# speech and phases. Files go to $(DEMO); the run folder is made anew.
DEMO ?= $(BUILD)/demo
demo: build
	$(BUILD)/gesturecl devices
	$(BUILD)/gesturecl smoke
	$(BUILD)/gesturecl synth -o $(DEMO)/corpus --minutes 10 --seed 1
	$(BUILD)/gesturecl synth -o $(DEMO)/unseen --minutes 3 --seed 99
	$(BUILD)/gesturecl prepare $(DEMO)/corpus -o $(DEMO)/cache -c configs/demo.toml --joint-map synthetic
	$(BUILD)/gesturecl prepare $(DEMO)/unseen -o $(DEMO)/unseen_cache -c configs/demo.toml --joint-map synthetic
	rm -rf $(DEMO)/run
	$(BUILD)/gesturecl train $(DEMO)/cache -o $(DEMO)/run -c configs/demo.toml
	$(BUILD)/gesturecl inspect $(DEMO)/run/model.safetensors
	$(BUILD)/gesturecl generate $(DEMO)/run $(DEMO)/unseen/synth_001.wav -o $(DEMO)/unseen_generated.bvh
	$(BUILD)/gesturecl generate $(DEMO)/run /usr/share/pocketsphinx/test/data/librivox/sense_and_sensibility_01_austen_64kb-0870.wav -o $(DEMO)/librivox_0870_generated.csv
	$(BUILD)/gesturecl eval $(DEMO)/run --data $(DEMO)/unseen_cache --split all --json $(DEMO)/eval.json --plots $(DEMO)/plots
	$(BUILD)/gesturecl view $(DEMO)/unseen_generated.bvh $(DEMO)/unseen/synth_001.bvh --audio $(DEMO)/unseen/synth_001.wav --phases $(DEMO)/unseen/synth_001.tsv --joint-map synthetic -o $(DEMO)/unseen.html
	@echo "demo: the run in $(DEMO)/run; generated motion in $(DEMO)/unseen_generated.bvh (an unseen take) and $(DEMO)/librivox_0870_generated.csv (real speech); the evaluation on the unseen takes in $(DEMO)/eval.json with plots in $(DEMO)/plots; generated beside real motion with the speech in $(DEMO)/unseen.html (open it in a browser)"

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/gesturecl bench --short

runtime:
	bash scripts/install-deps.sh --runtime
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DGESTURECL_BUILD_TESTS=OFF -DGESTURECL_BUILD_BENCH=OFF
	cmake --build $(BUILD) -j $(JOBS) --target gesturecl

install:
	cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD)
