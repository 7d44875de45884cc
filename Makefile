# Entry points of the README's Quick start. Every target first installs what is missing
# (scripts/install-deps.sh), then configures and builds Release in $(BUILD).
#   make demo    build, then run the main job
#   make test    build, then run every test with ctest
#   make bench   build, then run the benchmarks in short mode (gesturecl bench --short)
BUILD ?= build
JOBS ?= $(shell nproc)

.PHONY: deps configure build demo test bench clean

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job as far as it exists: a 2-minute synthetic corpus, prepared for training, and the
# six networks initialised and inspected (training comes with its issue). Files go to $(DEMO).
DEMO ?= $(BUILD)/demo
demo: build
	$(BUILD)/gesturecl devices
	$(BUILD)/gesturecl smoke
	$(BUILD)/gesturecl synth -o $(DEMO)/corpus --minutes 2 --seed 1
	$(BUILD)/gesturecl prepare $(DEMO)/corpus -o $(DEMO)/cache --joint-map synthetic
	$(BUILD)/gesturecl init -o $(DEMO)/init.safetensors --dataset $(DEMO)/cache
	$(BUILD)/gesturecl inspect $(DEMO)/init.safetensors

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/gesturecl bench --short

clean:
	rm -rf $(BUILD)
