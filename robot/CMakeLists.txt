# The KUKA LBR iiwa 14 R820 model: URDF (data, from ../shared/robot) + robot.yaml -> iiwa14::dynamics.
robot_codegen(iiwa14_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/iiwa14/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/iiwa14/iiwa14.urdf
  NAMESPACE iiwa14)
