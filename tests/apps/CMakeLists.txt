# Tests of the programs (apps/): their shell, the bring-up program's fault hooks, and the real-time
# programs as processes (CTest label "apps"; ctest -L apps):
#   test_apps_cli : static binary, --help, option/config errors, enforce-mode set-up failure, what the
#                   deployable iiwa-mpc links (no simulator, no fault injection)
#   test_apps_fri : iiwa-mpc + iiwa-robot-sim over UDP (loopback, network namespaces), the loop's
#                   allocation/page-fault check, robot timeout, robot gone, injected datagrams.
#                   Two SCHED_FIFO processes per test: one such test at a time (RESOURCE_LOCK
#                   rt_programs); beside them at most one other test (ctest -j2: an ordinary test or
#                   the VM's one busy thread), which SCHED_FIFO preempts.
include(GoogleTest)
add_executable(test_shell test_shell.cpp)
target_link_libraries(test_shell PRIVATE iiwa_shell GTest::gtest_main)
gtest_discover_tests(test_shell TEST_PREFIX "apps.")

add_executable(test_isa_choice test_isa_choice.cpp)
target_link_libraries(test_isa_choice PRIVATE iiwa_isa_choice iiwa_shell GTest::gtest_main)
gtest_discover_tests(test_isa_choice TEST_PREFIX "apps.")

# The fault hooks of iiwa-mpc-bringup and what the control cycle makes of their faults.
add_executable(test_fault_hooks test_fault_hooks.cpp ${CMAKE_SOURCE_DIR}/apps/bringup/fault_hooks.cpp)
target_include_directories(test_fault_hooks PRIVATE ${CMAKE_SOURCE_DIR}/apps/bringup)
target_link_libraries(test_fault_hooks PRIVATE iiwa_shell iiwa_loop_sim GTest::gtest_main)
gtest_discover_tests(test_fault_hooks TEST_PREFIX "apps.")

foreach(t cli fri)
  add_executable(test_apps_${t} test_apps_${t}.cpp)
  target_link_libraries(test_apps_${t} PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(test_apps_${t} PRIVATE
    IIWA_STATIC_APPS=$<BOOL:${IIWA_STATIC_APPS}>
    IIWA_MPC_EXE="$<TARGET_FILE:iiwa-mpc>"
    IIWA_MPC_BRINGUP_EXE="$<TARGET_FILE:iiwa-mpc-bringup>"
    IIWA_MPC_LINK_FILE="${CMAKE_BINARY_DIR}/apps/CMakeFiles/iiwa-mpc.dir/link.txt"
    IIWA_ROBOT_SIM_EXE="$<TARGET_FILE:iiwa-robot-sim>"
    IIWA_DRIVE_SIM_EXE="$<TARGET_FILE:iiwa-drive-sim>"
    IIWA_TASK_FILE="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
  add_dependencies(test_apps_${t} iiwa-mpc iiwa-mpc-bringup iiwa-robot-sim iiwa-drive-sim)
endforeach()
target_link_libraries(test_apps_fri PRIVATE iiwa_fri)  # encode_monitoring for the injected messages

gtest_discover_tests(test_apps_cli TEST_PREFIX "apps."
  PROPERTIES LABELS apps TIMEOUT 120)
gtest_discover_tests(test_apps_fri TEST_PREFIX "apps."
  PROPERTIES LABELS apps TIMEOUT 120 RESOURCE_LOCK rt_programs)

# The bus configuration file of iiwa-mpc --transport can.
add_executable(test_can_bus_config test_can_bus_config.cpp)
target_link_libraries(test_can_bus_config PRIVATE iiwa_controller_program GTest::gtest_main)
target_compile_definitions(test_can_bus_config PRIVATE IIWA_CAN_BUS_EXAMPLE="${CMAKE_SOURCE_DIR}/apps/iiwa_mpc/can_bus.example.yaml")
gtest_discover_tests(test_can_bus_config TEST_PREFIX "apps.")
