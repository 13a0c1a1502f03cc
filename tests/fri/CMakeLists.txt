# Tests of the FRI library (iiwa_fri): framing, codec, golden datagrams, fuzz, sessions, KUKA's
# stock clients, client against robot, UDP.
foreach(t framing codec golden fuzz client_session robot_session kuka_client exchange udp)
  add_executable(test_fri_${t} test_${t}.cpp)
  target_link_libraries(test_fri_${t} PRIVATE iiwa_fri test_support GTest::gtest_main)
  gtest_discover_tests(test_fri_${t} TEST_PREFIX fri.)
endforeach()
target_compile_definitions(test_fri_codec PRIVATE PROTOC_EXE="${PROTOC}" FRI_PROTO_DIR="${CMAKE_SOURCE_DIR}/fri/proto")
