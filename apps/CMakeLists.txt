# Programs built on the libraries:
#   closed_loop/ : simulated closed loop (controller + sim + scoring), shared by iiwa-sim, tests, tools
#   iiwa_sim/    : iiwa-sim, one closed loop as fast as possible with a JSON summary
add_library(iiwa_closed_loop STATIC closed_loop/src/closed_loop.cpp)
target_include_directories(iiwa_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)
target_link_libraries(iiwa_closed_loop PUBLIC iiwa_task iiwa_control iiwa_sim iiwa_solver)

add_executable(iiwa-sim iiwa_sim/main.cpp)
target_link_libraries(iiwa-sim PRIVATE iiwa_closed_loop CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(iiwa-sim PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
