# The simulated iiwa (true dynamics, robot-side gravity compensation, sensors).
add_library(iiwa_sim STATIC src/robot_sim.cpp)
target_include_directories(iiwa_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_sim PUBLIC iiwa14::dynamics)
target_link_libraries(iiwa_sim PUBLIC iiwa_safety)
