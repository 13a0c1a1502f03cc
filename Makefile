# Thin wrapper around CMake. `make test` and `make demo` install missing Debian packages first.
ISA ?= x86-64-v3
# A native build gets its own folder, so that it never replaces the deployable one.
BUILD ?= build$(if $(filter native,$(ISA)),-native,)
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=

.PHONY: all deps configure build test test-quick test-asan test-tsan fuzz soak faults hil bench bench-summary demo experiments wcet clean

all: build

deps:
	@tools/install-deps.sh

configure:
	@cmake -S . -B $(BUILD) -DIIWA_ISA=$(ISA) $(CMAKE_ARGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# ctest with the arguments $(1) in $(BUILD), then the tests it skipped with their reasons
# (tests/list_skipped.sh, from this run's LastTest.log; "skipped: none" when none); the exit status is ctest's.
RUN_CTEST = cd $(BUILD) || exit 2; rm -f Testing/Temporary/LastTest.log; ctest $(1); rc=$$?; \
  $(CURDIR)/tests/list_skipped.sh Testing/Temporary/LastTest.log; exit $$rc

test: deps build
	@$(call RUN_CTEST,--output-on-failure -j $(JOBS))

# The edit-compile loop: everything but the VM tests (CTest label hil).
test-quick: deps build
	@$(call RUN_CTEST,--output-on-failure -j $(JOBS) -LE hil)

# The test suite under ASan + UBSan (build-asan/) and under TSan (build-tsan/: the threaded and
# multi-process parts: the log thread and the SPSC ring, the loop, the node worker of --threads 2, the two
# programs over UDP). The VM tests (label hil) boot the static deployable binaries and are not part of
# these. gcc's sanitizers, the Release flags (-O3) plus -g.
# As for TSan below: every process's ASan/UBSan/LSan report goes to build-asan/asan-reports/ and fails the
# target; the tests that judge wall-clock timing (compute budgets, two programs at 1 kHz over UDP, the fault
# campaign) run but are judged on reports only: the instrumented MPC is an order of magnitude slower (its
# fastest tick 1.2 ms), so at 1 kHz it falls back to the damped hold.
ASAN_REPORTS = $(CURDIR)/build-asan/asan-reports
ASAN_ENV = ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:log_path=$(ASAN_REPORTS)/asan \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$(ASAN_REPORTS)/ubsan
ASAN_REALTIME_TESTS = ^(MpcRti\.SlowNodes|MpcRti\.OneSlowNode|apps\.AppsLoopback\.|apps\.AppsNetns\.|apps\.AppsRealtime\.|apps\.AppsRobot\.|apps\.AppsClient\.|apps\.Versions/AppsFriVersion\.|faults\.reduced)
test-asan: deps
	@cmake -S . -B build-asan -DIIWA_ISA=$(ISA) -DIIWA_SANITIZE=address $(CMAKE_ARGS) >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@rm -rf build-asan/asan-reports && mkdir -p build-asan/asan-reports
	@cd build-asan && $(ASAN_ENV) ctest --output-on-failure -j $(JOBS) -LE hil -E '$(ASAN_REALTIME_TESTS)'
	@cd build-asan && $(ASAN_ENV) ctest -j 1 -R '$(ASAN_REALTIME_TESTS)' >asan-reports/realtime-tests.log 2>&1; \
	  echo "real-time tests under ASan (judged on sanitizer reports only): $$(grep -E 'tests passed' asan-reports/realtime-tests.log)"
	@if ls build-asan/asan-reports/asan.* build-asan/asan-reports/ubsan.* >/dev/null 2>&1; then \
	  cat build-asan/asan-reports/*san.*; echo "sanitizer reports: build-asan/asan-reports/"; exit 1; \
	  else echo "no ASan/UBSan/LSan report"; fi
# TSan covers the threads: the loop with its log thread and SPSC ring, the two-process tests (the programs
# they run), FRI and CAN; only those targets are built (the dynamics and solver have no threads).
TSAN_TARGETS = test_rt test_loop_cycle test_fault_hooks test_fri_client_session test_fri_codec test_fri_exchange \
  test_fri_framing test_fri_fuzz test_fri_golden test_fri_kuka_client test_fri_robot_session test_fri_udp \
  test_can_protocol test_can_bus test_apps_cli test_apps_fri test_mpc_threads iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim \
  iiwa-drive-sim iiwa-fault-proxy
# Every process's TSan report goes to build-tsan/tsan-reports/ (the two-process tests' programs too), and
# any report fails the target. Under TSan the MPC runs 5-15x slower (compute p99 627 us at N = 30), so the
# tests that judge the 1 kHz loop's timing or tracking (two programs over UDP at 1 kHz, a real 1 kHz loop)
# run but are judged on TSan reports only.
TSAN_OPTS = halt_on_error=1:second_deadlock_stack=1:log_path=$(CURDIR)/build-tsan/tsan-reports/tsan
TSAN_REALTIME_TESTS = ^(rt\.RealLoop\.|apps\.AppsLoopback\.|apps\.AppsNetns\.|apps\.AppsRealtime\.|apps\.AppsClient\.BadDatagrams|apps\.Versions/AppsFriVersion\.)
test-tsan: deps
	@cmake -S . -B build-tsan -DIIWA_ISA=$(ISA) -DIIWA_SANITIZE=thread $(CMAKE_ARGS) >/dev/null
	@cmake --build build-tsan -j $(JOBS) --target $(TSAN_TARGETS)
	@rm -rf build-tsan/tsan-reports && mkdir -p build-tsan/tsan-reports
	@cd build-tsan && TSAN_OPTIONS=$(TSAN_OPTS) ctest --output-on-failure -j $(JOBS) -R '^(rt|loop|apps|fri|can|MpcThreads)\.' -E '$(TSAN_REALTIME_TESTS)'
	@cd build-tsan && TSAN_OPTIONS=$(TSAN_OPTS) ctest -j $(JOBS) -R '$(TSAN_REALTIME_TESTS)' >tsan-reports/realtime-tests.log 2>&1; \
	  echo "real-time tests under TSan (judged on TSan reports only): $$(grep -E 'tests passed' tsan-reports/realtime-tests.log)"
	@if ls build-tsan/tsan-reports/tsan.* >/dev/null 2>&1; then cat build-tsan/tsan-reports/tsan.*; \
	  echo "ThreadSanitizer reports: build-tsan/tsan-reports/"; exit 1; else echo "no ThreadSanitizer report"; fi

# libFuzzer with ASan + UBSan (clang, build-fuzz/): every target in tests/fuzz for FUZZ_RUNS executions or FUZZ_MAX_SECONDS,
# from its seed corpus; new interesting inputs go to build-fuzz/corpus/ (tools/fuzz/run.sh).
FUZZ_RUNS ?= 1000000
FUZZ_MAX_SECONDS ?= 1200
fuzz:
	@tools/install-deps.sh fuzz
	@CC=clang CXX=clang++ cmake -S . -B build-fuzz -DIIWA_ISA=$(ISA) -DIIWA_FUZZ=ON $(CMAKE_ARGS) >/dev/null
	@cmake --build build-fuzz -j $(JOBS) --target $$(ls tests/fuzz/fuzz_*.cpp | sed 's|.*/\(fuzz_[a-z_]*\)\.cpp|\1|' | tr '\n' ' ')
	@tools/fuzz/run.sh build-fuzz $(FUZZ_RUNS) $(FUZZ_MAX_SECONDS)

# 10^6 cycles of the controller loop (in-process arm, cycles back to back): allocations, page faults,
# resident memory and the compute tail after warm-up (tools/soak.sh; results/soak/).
SOAK_CYCLES ?= 1000000
soak: deps build
	@tools/soak.sh $(BUILD) $(SOAK_CYCLES) results/soak

# The PREEMPT_RT target in a VM (tools/hil/run.sh): Debian's RT kernel under qemu runs the test plan
# on the static binaries; results/hil/summary.json.
hil: deps build
	@tools/hil/run.sh --build $(BUILD) --out results/hil

# Benchmarks run the deployable build (build/): iiwa-bench carries the avx512 and the avx2 paths
# (cmake/isa_paths.cmake) and runs the best one this CPU has; BENCH_ARGS=--isa avx2 forces the other.
# BENCH_ISA=native measures a -march=native build (build-native/) instead, for comparison only.
# Before a run, as root, the page cache is written back and dropped: a binary run from the pages its
# linker just wrote measures slower than the same bytes read afresh on this VM (bench/README.md).
# BENCH_KEEP_CACHE=1 skips it.
BENCH_ISA ?= x86-64-v3
BENCH_BUILD = build$(if $(filter native,$(BENCH_ISA)),-native,)
BENCH_BUILD_BENCH = cmake -S . -B $(BENCH_BUILD) -DIIWA_ISA=$(BENCH_ISA) $(CMAKE_ARGS) >/dev/null && \
	  cmake --build $(BENCH_BUILD) -j $(JOBS) --target iiwa-bench
BENCH_FRESH_PAGES = if [ -z "$(BENCH_KEEP_CACHE)" ] && [ -w /proc/sys/vm/drop_caches ]; then \
	  sync && echo 1 > /proc/sys/vm/drop_caches && echo "bench: page cache dropped (fresh pages for the binary)"; fi
bench: deps
	@$(BENCH_BUILD_BENCH)
	@$(BENCH_FRESH_PAGES)
	@$(BENCH_BUILD)/bin/iiwa-bench $(BENCH_ARGS)

# The generated dynamics beside Pinocchio 3.7 and the speed targets (ticks, feedback latency, cold solves)
# beside Crocoddyl, for each ISA path: medians of 3-5 repetitions, pinned to the last CPU (tools/bench_summary.sh).
bench-summary: deps
	@$(BENCH_BUILD_BENCH)
	@$(BENCH_FRESH_PAGES)
	@tools/bench_summary.sh $(BENCH_BUILD)

demo: deps build
	@tools/demo/run.sh $(BUILD)

# The paper's figures in simulation (tools/experiments/README.md): CSV, PNG and summary.md in results/experiments/.
experiments: deps build
	@tools/experiments/run_all.sh $(BUILD)/bin results/experiments

# The fault campaign (tools/faults/run_faults.py): every fault class on the FRI link (iiwa-fault-proxy between
# iiwa-robot-sim and iiwa-mpc) and inside the controller (its test hook), a few trials each; prints the table,
# writes results/faults/summary.json, fails when a class misses its target. FAULTS_ARGS: e.g. --trials 3.
faults: deps build
	@/usr/bin/python3 tools/faults/run_faults.py --bin $(BUILD)/bin --out results/faults $(FAULTS_ARGS)

# Worst-case execution time (tools/wcet/README.md): the MPC's phases per horizon (30, 100) and condition
# (warm, cold caches, stress-ng on the other CPU, the forced worst path, with the budget), callgrind's
# instruction counts, the extreme-value analysis: results/wcet/summary.json, report.md, plots/ (~12 min).
# WCET_ARGS: e.g. --scale 0.1 for a short run.
# callgrind (valgrind 3.19) cannot decode every AVX2 instruction of the x86-64-v3 build: the instruction
# counts come from an x86-64-v2 build of iiwa-wcet (build-v2/; WCET_CALLGRIND=0 skips them).
WCET_CALLGRIND ?= 1
wcet: deps build
	@if [ "$(WCET_CALLGRIND)" = 1 ]; then mkdir -p build-v2 && { cmake -S . -B build-v2 -DIIWA_ISA=x86-64-v2 $(CMAKE_ARGS) && \
	  cmake --build build-v2 -j $(JOBS) --target iiwa-wcet; } >build-v2/build.log 2>&1 || \
	  echo "wcet: the x86-64-v2 build failed (build-v2/build.log): no instruction counts"; fi
	@tools/wcet/run.sh --bin $(BUILD)/bin --out results/wcet \
	  $(if $(filter 1,$(WCET_CALLGRIND)),--callgrind-bin build-v2/bin,--no-callgrind) $(WCET_ARGS)

clean:
	rm -rf $(BUILD)
