# The FDDP solver.
#   iiwa_solver_core : robot-agnostic solver, costs, box-QP, the LinearRobot mock (Eigen only)
#   iiwa_solver      : + the iiwa14 RobotModel, the reach task and the problem-file parser
#   iiwa-ocp         : solves every problem of a reference-format JSON file
add_library(iiwa_solver_core STATIC
  src/problem.cpp
  src/costs.cpp
  src/node.cpp
  src/box_qp.cpp
  src/fddp.cpp
  src/fddp_setup.cpp
  src/node_pass.cpp
  src/node_worker.cpp
  src/linear_robot.cpp)
target_include_directories(iiwa_solver_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(iiwa_solver_core PUBLIC Eigen3::Eigen Threads::Threads)

if(TARGET iiwa14::dynamics)
  add_library(iiwa_solver STATIC
    src/iiwa_robot.cpp
    src/reach.cpp
    src/problem_json.cpp)
  target_link_libraries(iiwa_solver
    PUBLIC iiwa_solver_core
    PRIVATE iiwa14::dynamics ur5::dynamics nlohmann_json::nlohmann_json)

  add_executable(iiwa-ocp apps/iiwa_ocp.cpp)
  target_link_libraries(iiwa-ocp PRIVATE iiwa_solver iiwa_shell CLI11::CLI11 nlohmann_json::nlohmann_json)
  iiwa_isa_program(iiwa-ocp)
else()
  message(WARNING "solver: target iiwa14::dynamics not found; building iiwa_solver_core only")
endif()
