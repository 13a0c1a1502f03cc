# The simulated iiwa (true dynamics, robot-side gravity compensation, sensors, the safety controller).
add_library(iiwa_sim STATIC src/robot_sim.cpp src/plant.cpp src/safety_monitor.cpp)
target_include_directories(iiwa_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_sim PUBLIC iiwa_robots iiwa_safety)

# The arm behind the drive bus: the simulated arm without a robot controller, one simulated motor per
# joint (the firmware's motor HAL) and the joints' holding brakes (iiwa-drive-sim, the in-process bus tests).
add_library(iiwa_sim_drives STATIC src/drive_plant.cpp)
target_link_libraries(iiwa_sim_drives PUBLIC iiwa_sim iiwa_firmware)
