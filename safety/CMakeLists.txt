# iiwa_safety: header-only pieces every side of the bus may use (the controller's guard, the simulated
# robot, the drive firmware): the damped hold. No dependency.
add_library(iiwa_safety INTERFACE)
target_include_directories(iiwa_safety INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
