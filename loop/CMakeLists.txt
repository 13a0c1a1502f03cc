# iiwa_loop: the control loop every transport plugs into (loop/transport.hpp, cycle.hpp,
# control_loop.hpp) and the report every loop program writes (report.hpp). One library per transport:
#   iiwa_loop_fri : the FRI client (fri/, UDP), phase-locked to the robot
#   iiwa_loop_sim : the simulated arm in-process (sim/)
#   iiwa_loop_can : the drive bus (below)
# fault_injection: the TEST HOOK decorators of iiwa-mpc --inject-fault (loop/fault_injection.hpp).
add_library(iiwa_loop STATIC src/report.cpp src/transport.cpp src/fault_injection.cpp)
target_include_directories(iiwa_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_loop PUBLIC iiwa_control iiwa_guard iiwa_rt nlohmann_json::nlohmann_json)

if(TARGET iiwa_fri)
  add_library(iiwa_loop_fri STATIC src/fri_transport.cpp)
  target_link_libraries(iiwa_loop_fri PUBLIC iiwa_loop iiwa_fri)
endif()

add_library(iiwa_loop_sim STATIC src/sim_transport.cpp)
target_link_libraries(iiwa_loop_sim PUBLIC iiwa_loop iiwa_sim)

#   iiwa_loop_can : the CANopen master of the CiA 402 drive bus (can/); the port is given (SocketCAN in
#                   iiwa-mpc, an in-process fake bus in the tests)
add_library(iiwa_loop_can STATIC src/can_transport.cpp src/can_startup.cpp src/can_report.cpp)
target_link_libraries(iiwa_loop_can PUBLIC iiwa_loop iiwa_can_protocol)
