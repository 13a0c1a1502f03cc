# Thin wrapper around CMake. `make test` and `make demo` install missing Debian packages first.
ISA ?= x86-64-v3
# A native build gets its own folder, so that it never replaces the deployable one.
BUILD ?= build$(if $(filter native,$(ISA)),-native,)
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: all deps configure build test bench demo experiments clean

all: build

deps:
	@tools/install-deps.sh

configure:
	@cmake -S . -B $(BUILD) -DIIWA_ISA=$(ISA) $(CMAKE_ARGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: deps build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: deps build
	@$(BUILD)/bin/iiwa-bench $(BENCH_ARGS)

demo: deps build
	@tools/demo/run.sh $(BUILD)

# The paper's figures in simulation (tools/experiments/README.md): CSV, PNG and summary.md in results/experiments/.
experiments: deps build
	@tools/experiments/run_all.sh $(BUILD)/bin results/experiments

clean:
	rm -rf $(BUILD)
