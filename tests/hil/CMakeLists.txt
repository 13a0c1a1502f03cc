# The PREEMPT_RT target in a VM (tools/hil/, `make hil`); CTest label "hil" (`make test-quick` skips it).
#   hil.kernel   : tools/hil/fetch-kernel.sh, Debian's RT kernel into build/hil/kernel once (FIXTURES_SETUP
#                  hil_kernel): every VM test reads it, none writes it
#   hil.plan     : tools/hil/run.sh, the whole plan in Debian's RT kernel under qemu, results in
#                  build/hil-test/plan/ (fails, naming the reason, when qemu or the kernel package
#                  cannot be had: never skipped)
#   hil.HilSummary.* : test_hil_summary, what a reviewer checks in that run's summary.json (needs hil.plan)
#   hil.HilRateChoice.* : test_hil_summary, the tcg_slowdown step's rate rule on fixture tick figures
#                  (run-plan.sh with that step on the host, fixtures/tick_bin/iiwa-mpc-bringup): no VM, no label
#   hil.Faults*  : test_hil_faults: missing kernel image, hung guest, kernel panic, a module that fails
#                  to load, a failing step: each stops within its timeout, exits non-zero naming the
#                  cause and leaves no qemu running
# Each qemu is one busy host thread (TCG with instruction-counted guest time, so a second host core busy
# with an ordinary test, another VM or the two-process program tests does not change what the guest
# measures) and has its own output folder: the VM tests run beside the others, the tests that load the
# whole host included (the fault campaign and the WCET run: every CPU but one, tests/CMakeLists.txt).
# hil.plan has the highest COST after the kernel fetch, so that it starts first.
set(HIL_TEST_DIR ${CMAKE_BINARY_DIR}/hil-test)
add_test(NAME hil.kernel COMMAND ${CMAKE_SOURCE_DIR}/tools/hil/fetch-kernel.sh ${CMAKE_BINARY_DIR}/hil/kernel)
set_tests_properties(hil.kernel PROPERTIES LABELS hil TIMEOUT 600 COST 20000 FIXTURES_SETUP hil_kernel)
add_test(NAME hil.plan
  COMMAND ${CMAKE_SOURCE_DIR}/tools/hil/run.sh --build ${CMAKE_BINARY_DIR} --out ${HIL_TEST_DIR}/plan)
set_tests_properties(hil.plan PROPERTIES LABELS hil TIMEOUT 1200 COST 10000
  FIXTURES_REQUIRED hil_kernel FIXTURES_SETUP hil_plan)

foreach(t summary faults)
  add_executable(test_hil_${t} test_hil_${t}.cpp)
  target_link_libraries(test_hil_${t} PRIVATE test_support nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_hil_${t} PRIVATE
    HIL_RUN="${CMAKE_SOURCE_DIR}/tools/hil/run.sh"
    HIL_BUILD_DIR="${CMAKE_BINARY_DIR}"
    HIL_TEST_DIR="${HIL_TEST_DIR}"
    HIL_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
endforeach()
gtest_discover_tests(test_hil_summary TEST_PREFIX "hil." TEST_FILTER "HilSummary.*"
  PROPERTIES LABELS hil TIMEOUT 60 FIXTURES_REQUIRED hil_plan)
gtest_discover_tests(test_hil_summary TEST_PREFIX "hil." TEST_FILTER "HilRateChoice.*"
  PROPERTIES TIMEOUT 120)
gtest_discover_tests(test_hil_faults TEST_PREFIX "hil."
  PROPERTIES LABELS hil TIMEOUT 600 COST 100 FIXTURES_REQUIRED hil_kernel)
