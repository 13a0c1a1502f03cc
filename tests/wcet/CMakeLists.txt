# The bounded real-time path (tools/wcet/README.md; CTest names start with "wcet.": ctest -R wcet).
include(GoogleTest)

add_executable(test_wcet_bounds test_bounds.cpp)
target_link_libraries(test_wcet_bounds PRIVATE iiwa_control_config iiwa_fri iiwa_can_master iiwa_rt GTest::gtest_main)
target_compile_definitions(test_wcet_bounds PRIVATE
  IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml"
  WCET_README="${CMAKE_SOURCE_DIR}/tools/wcet/README.md")
gtest_discover_tests(test_wcet_bounds TEST_PREFIX wcet.)

# make wcet's chain at tiny sample counts (tools/wcet/run.sh, analyse.py; no callgrind): it measures every
# condition at N = 30 and writes the report; the figures of so few samples mean nothing (label wcet).
add_test(NAME wcet.smoke COMMAND ${CMAKE_SOURCE_DIR}/tools/wcet/run.sh --bin ${CMAKE_BINARY_DIR}/bin
  --out ${CMAKE_CURRENT_BINARY_DIR}/smoke --horizons 30 --scale 0.01 --warmup 5 --no-callgrind)
# stress-ng loads the other CPUs: every CPU but one and the rt_programs lock (tests/CMakeLists.txt).
set_tests_properties(wcet.smoke PROPERTIES LABELS wcet TIMEOUT 240 COST 4000
  PROCESSORS ${IIWA_WHOLE_HOST_PROCESSORS} RESOURCE_LOCK rt_programs)
