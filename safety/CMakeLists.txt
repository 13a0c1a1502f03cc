# safety/: the one safety layer of the project.
#   iiwa_safety : header-only, no dependency: the damped hold (the one defined fallback torque), used by
#                 every side of the bus (the controller's guard, the simulated robot, the drive firmware)
#   iiwa_guard  : the command guard between a controller and the wire (checks the measurement, replaces a
#                 fallback by the damped hold, enforces the torque box and rate limit)
add_library(iiwa_safety INTERFACE)
target_include_directories(iiwa_safety INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(iiwa_guard STATIC src/command_guard.cpp)
target_link_libraries(iiwa_guard PUBLIC iiwa_safety iiwa_control)
