# Tests of the real-time programs as processes (CTest label "apps"; ctest -L apps):
#   test_apps_cli : static binary, --help, option/config errors, enforce-mode set-up failure
#   test_apps_fri : iiwa-mpc + iiwa-robot-sim over UDP (loopback, network namespaces), the loop's
#                   allocation/page-fault check, robot timeout, robot gone, injected datagrams.
#                   Two SCHED_FIFO processes per test: RUN_SERIAL.
foreach(t cli fri)
  add_executable(test_apps_${t} test_apps_${t}.cpp)
  target_link_libraries(test_apps_${t} PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_apps_${t} PRIVATE
    IIWA_STATIC_APPS=$<BOOL:${IIWA_STATIC_APPS}>
    IIWA_MPC_EXE="$<TARGET_FILE:iiwa-mpc>"
    IIWA_ROBOT_SIM_EXE="$<TARGET_FILE:iiwa-robot-sim>"
    IIWA_DRIVE_SIM_EXE="$<TARGET_FILE:iiwa-drive-sim>"
    IIWA_TASK_FILE="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
  add_dependencies(test_apps_${t} iiwa-mpc iiwa-robot-sim iiwa-drive-sim)
endforeach()
target_link_libraries(test_apps_fri PRIVATE iiwa_fri)  # encode_monitoring for the injected messages

gtest_discover_tests(test_apps_cli TEST_PREFIX "apps."
  PROPERTIES LABELS apps TIMEOUT 120)
gtest_discover_tests(test_apps_fri TEST_PREFIX "apps."
  PROPERTIES LABELS apps TIMEOUT 120 RUN_SERIAL TRUE)
