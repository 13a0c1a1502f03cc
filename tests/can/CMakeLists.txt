# Host-side tests of the drive bus (no SocketCAN here): the wire layout and its budget, the candump
# format, the drive firmware through its HAL, and the master with seven drives on an in-process bus.
include(GoogleTest)

add_executable(test_can_protocol test_protocol.cpp test_bus_budget.cpp test_candump.cpp)
target_link_libraries(test_can_protocol PRIVATE iiwa_can_protocol iiwa14::dynamics GTest::gtest_main)
gtest_discover_tests(test_can_protocol TEST_PREFIX "can.")

add_executable(test_firmware test_drive.cpp)
target_link_libraries(test_firmware PRIVATE iiwa_firmware GTest::gtest_main)
gtest_discover_tests(test_firmware TEST_PREFIX "firmware.")

add_executable(test_can_bus test_can_transport.cpp)
target_link_libraries(test_can_bus PRIVATE iiwa_loop_can iiwa_sim_drives iiwa_sim_task GTest::gtest_main)
gtest_discover_tests(test_can_bus TEST_PREFIX "can.")

# The firmware library as a microcontroller would link it: no heap, no exceptions, no RTTI.
add_test(NAME firmware_no_heap
  COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:iiwa_firmware> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.cmake)
