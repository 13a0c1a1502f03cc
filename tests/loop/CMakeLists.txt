# Tests of the control loop (loop/): the cycle and the loop with fake transport, controller and clock.
include(GoogleTest)
add_executable(test_loop_cycle test_control_loop.cpp)
target_link_libraries(test_loop_cycle PRIVATE iiwa_loop test_support GTest::gtest_main)
gtest_discover_tests(test_loop_cycle TEST_PREFIX "loop.")

# The TEST HOOK decorators (loop/fault_injection.hpp) and the in-process robot's safety stop (SimTransport).
add_executable(test_loop_fault_hooks test_fault_hooks.cpp)
target_link_libraries(test_loop_fault_hooks PRIVATE iiwa_loop_sim GTest::gtest_main)
gtest_discover_tests(test_loop_fault_hooks TEST_PREFIX "loop.")
