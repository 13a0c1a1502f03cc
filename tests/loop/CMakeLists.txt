# Tests of the control loop (loop/): the cycle and the loop with fake transport, controller and clock.
include(GoogleTest)
add_executable(test_loop_cycle test_control_loop.cpp)
target_link_libraries(test_loop_cycle PRIVATE iiwa_loop test_support GTest::gtest_main)
gtest_discover_tests(test_loop_cycle TEST_PREFIX "loop.")
