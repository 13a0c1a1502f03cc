# The robot models: URDF (data, from ../shared/robot, unedited for the Panda and the UR5) + robot.yaml
# -> <name>::dynamics. IIWA_ROBOTS lists them for the tools that take --robot (robot-dyncheck).
robot_codegen(iiwa14_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/iiwa14/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/iiwa14/iiwa14.urdf
  NAMESPACE iiwa14)
robot_codegen(panda_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/panda/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/panda/panda.urdf
  NAMESPACE panda)
robot_codegen(ur5_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/ur5/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/ur5/ur5.urdf
  NAMESPACE ur5)
set(IIWA_ROBOTS iiwa14 panda ur5 CACHE INTERNAL "the generated robots")

# The robot registry (robots/registry.hpp): a robot's name -> its RobotModel (the generated adapter), joint
# names, limits, armature and the simulated arm's settings. Read by control/, sim/ and the programs.
add_library(iiwa_robots STATIC src/registry.cpp)
target_include_directories(iiwa_robots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_robots PUBLIC iiwa_solver_core PRIVATE iiwa14::dynamics panda::dynamics ur5::dynamics)
