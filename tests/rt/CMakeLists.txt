# Tests of the rt/ library and the jitter probe (CTest names start with "rt.": ctest -R rt).
include(GoogleTest)

add_executable(test_rt
  test_spsc_ring.cpp
  test_log_writer.cpp
  test_periodic.cpp
  test_phase_lock.cpp
  test_latency_histogram.cpp
  test_cyclictest_format.cpp
  test_setup.cpp
  test_loop.cpp
  test_probe_cli.cpp
  test_code_pages.cpp)
target_link_libraries(test_rt PRIVATE iiwa_rt test_support nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(test_rt PRIVATE
  RT_PROBE_EXE="$<TARGET_FILE:iiwa-rt-probe>"
  RT_HIST_EXE="$<TARGET_FILE:iiwa-rt-hist>"
  RT_FIXTURE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  RT_COMPARE_SCRIPT="${CMAKE_SOURCE_DIR}/tools/jitter/compare_cyclictest.sh")
add_dependencies(test_rt iiwa-rt-probe iiwa-rt-hist)
gtest_discover_tests(test_rt TEST_PREFIX "rt." DISCOVERY_TIMEOUT 60)
