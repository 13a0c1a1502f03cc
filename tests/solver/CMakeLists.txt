# Solver tests. Core tests run against the LinearRobot mock; the iiwa tests need the
# generated dynamics and the reference file.
include(GoogleTest)

add_executable(test_solver_core
  test_box_qp.cpp
  test_lq.cpp
  test_solver_logic.cpp)
target_link_libraries(test_solver_core PRIVATE iiwa_solver_core iiwa_control test_support GTest::gtest_main)
gtest_discover_tests(test_solver_core DISCOVERY_TIMEOUT 60)

if(TARGET iiwa_solver)
  add_executable(test_solver_iiwa
      test_derivatives.cpp
    test_reference.cpp
    test_problem_json.cpp
    test_iiwa_solver.cpp
    test_generated_robot.cpp
    test_ur5_solver.cpp)
  target_link_libraries(test_solver_iiwa PRIVATE iiwa_solver iiwa_control test_support GTest::gtest_main nlohmann_json::nlohmann_json
    iiwa14::dynamics panda::dynamics ur5::dynamics)
  target_compile_definitions(test_solver_iiwa PRIVATE
    IIWA_REFERENCE_FILE="${IIWA_SHARED_DIR}/reference/reach_public.json"
    IIWA_BOX_REFERENCE_FILE="${IIWA_SHARED_DIR}/reference/box_public.json"
    IIWA_OCP_EXE="$<TARGET_FILE:iiwa-ocp>")
  add_dependencies(test_solver_iiwa iiwa-ocp)
  gtest_discover_tests(test_solver_iiwa DISCOVERY_TIMEOUT 60)
endif()
