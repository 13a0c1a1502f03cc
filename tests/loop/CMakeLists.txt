# Tests of the control loop (loop/): the cycle and the loop with fake transport, controller and clock,
# and the in-process robot's safety stop through SimTransport.
include(GoogleTest)
add_executable(test_loop_cycle test_control_loop.cpp test_sim_transport.cpp)
target_link_libraries(test_loop_cycle PRIVATE iiwa_loop_sim test_support GTest::gtest_main)
gtest_discover_tests(test_loop_cycle TEST_PREFIX "loop.")
