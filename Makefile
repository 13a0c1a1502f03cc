# Thin wrapper around CMake. `make test` and `make demo` install missing Debian packages first.
ISA ?= x86-64-v3
# A native build gets its own folder, so that it never replaces the deployable one.
BUILD ?= build$(if $(filter native,$(ISA)),-native,)
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: all deps configure build test bench bench-summary demo experiments clean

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

# The generated dynamics beside Pinocchio 3.7 (medians of 5, pinned to the last CPU), and the MPC tick.
bench-summary: deps build
	@json=$$(mktemp) && cpu=$$(( $$(nproc) - 1 )) && \
	  taskset -c $$cpu $(BUILD)/bin/iiwa-bench --benchmark_filter='^(ee_|rnea|gravity|nle|crba|minv|aba|node_pass)' \
	    --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=json >$$json 2>/dev/null && \
	  /usr/bin/python3 tools/bench_summary.py $$json; rm -f $$json
	@taskset -c $$(( $$(nproc) - 1 )) $(BUILD)/bin/iiwa-bench --benchmark_filter=mpc_controller 2>/dev/null | grep mpc_controller

demo: deps build
	@tools/demo/run.sh $(BUILD)

# The paper's figures in simulation (tools/experiments/README.md): CSV, PNG and summary.md in results/experiments/.
experiments: deps build
	@tools/experiments/run_all.sh $(BUILD)/bin results/experiments

clean:
	rm -rf $(BUILD)
