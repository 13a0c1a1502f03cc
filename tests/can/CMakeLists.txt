# Host-side tests of the drive bus (no SocketCAN here): the wire layout and its budget, the candump
# format, the drive firmware through its HAL, and the master with six or seven drives on an in-process bus.
include(GoogleTest)

add_executable(test_can_protocol test_protocol.cpp test_bus_budget.cpp test_candump.cpp)
target_link_libraries(test_can_protocol PRIVATE iiwa_can_protocol iiwa14::dynamics GTest::gtest_main)
gtest_discover_tests(test_can_protocol TEST_PREFIX "can.")

add_executable(test_firmware test_drive.cpp test_conformance.cpp)
target_link_libraries(test_firmware PRIVATE iiwa_firmware GTest::gtest_main)
gtest_discover_tests(test_firmware TEST_PREFIX "firmware.")

add_executable(test_can_bus test_can_transport.cpp)
target_link_libraries(test_can_bus PRIVATE iiwa_loop_can iiwa_sim_drives iiwa_sim_task GTest::gtest_main)
target_compile_definitions(test_can_bus PRIVATE IIWA_TASK_DIR="${PROJECT_SOURCE_DIR}/robot/tasks")
gtest_discover_tests(test_can_bus TEST_PREFIX "can.")

# The firmware library as a microcontroller would link it: no heap, no exceptions, no RTTI.
add_test(NAME firmware_no_heap
  COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:iiwa_firmware> -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.cmake)

# The EDS file against the object dictionary (SDO only, as a configuration tool).
add_executable(test_eds test_eds.cpp)
target_link_libraries(test_eds PRIVATE iiwa_firmware GTest::gtest_main)
target_compile_definitions(test_eds PRIVATE IIWA_DRIVE_EDS="${PROJECT_SOURCE_DIR}/firmware/iiwa_drive.eds")
gtest_discover_tests(test_eds TEST_PREFIX "firmware.")

# The same dictionary read by an independent EDS parser: the npm package `canopen` (tools/install-deps.sh
# installs it under /opt/iiwa-npm; IIWA_NPM_PREFIX overrides). Skipped, saying why, without node or it.
add_executable(od_dump od_dump.cpp)
target_link_libraries(od_dump PRIVATE iiwa_firmware)
add_test(NAME firmware.EdsReadByTheNpmCanopenParser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/eds_npm_check.sh $<TARGET_FILE:od_dump> ${PROJECT_SOURCE_DIR}/firmware/iiwa_drive.eds
          ${CMAKE_CURRENT_SOURCE_DIR}/eds_check.js)
set_tests_properties(firmware.EdsReadByTheNpmCanopenParser PROPERTIES SKIP_RETURN_CODE 77)

# The CANopen master against the firmware, without the loop.
add_executable(test_can_master test_master.cpp)
target_link_libraries(test_can_master PRIVATE iiwa_can_master iiwa_firmware GTest::gtest_main)
gtest_discover_tests(test_can_master TEST_PREFIX "can.")

# The bus sized by the robot: six- and seven-node buses (the UR5's and the Panda's joints), a missing and
# an extra node, a count the shared frame cannot hold, the budget per count.
add_executable(test_can_bus_size test_bus_size.cpp)
target_link_libraries(test_can_bus_size PRIVATE iiwa_can_master iiwa_firmware panda::dynamics ur5::dynamics GTest::gtest_main)
gtest_discover_tests(test_can_bus_size TEST_PREFIX "can.")

# Another robot's bus end to end: the Panda's drives around the simulated Panda, through the transport.
add_executable(test_can_bus_robot test_bus_robot.cpp)
target_link_libraries(test_can_bus_robot PRIVATE iiwa_loop_can iiwa_sim_drives GTest::gtest_main)
gtest_discover_tests(test_can_bus_robot TEST_PREFIX "can.")

# The npm package canopen as the master of one drive (drive_bridge over stdin / stdout).
add_executable(drive_bridge drive_bridge.cpp)
target_link_libraries(drive_bridge PRIVATE iiwa_firmware)
add_test(NAME firmware.NpmCanopenAsTheMaster
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/npm_master_check.sh $<TARGET_FILE:drive_bridge> ${CMAKE_CURRENT_SOURCE_DIR}/npm_master_check.js)
set_tests_properties(firmware.NpmCanopenAsTheMaster PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
