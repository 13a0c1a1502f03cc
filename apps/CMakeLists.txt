# Programs built on the libraries:
#   closed_loop/ : simulated closed loop (controller + sim + scoring), shared by iiwa-sim, tests, tools
#   iiwa_sim/    : iiwa-sim, one closed loop as fast as possible with a JSON summary
add_library(iiwa_closed_loop STATIC closed_loop/src/closed_loop.cpp)
target_include_directories(iiwa_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)
target_link_libraries(iiwa_closed_loop PUBLIC iiwa_task iiwa_control iiwa_sim iiwa_solver)

add_executable(iiwa-sim iiwa_sim/main.cpp)
target_link_libraries(iiwa-sim PRIVATE iiwa_closed_loop CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(iiwa-sim PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")

# --- the real-time programs (issue 5): need the rt/ and fri/ libraries --------------------------
if(TARGET iiwa_rt AND TARGET iiwa_fri)
  # The built-in task config: the static binary must run on a machine without this source tree.
  set(IIWA_DEFAULT_TASK_FILE ${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml)
  set(IIWA_GENERATED_APPS_DIR ${CMAKE_BINARY_DIR}/generated/apps)
  add_custom_command(
    OUTPUT ${IIWA_GENERATED_APPS_DIR}/default_task.hpp
    COMMAND ${CMAKE_COMMAND} -DIN=${IIWA_DEFAULT_TASK_FILE} -DOUT=${IIWA_GENERATED_APPS_DIR}/default_task.hpp
            -P ${CMAKE_CURRENT_SOURCE_DIR}/common/embed_text.cmake
    DEPENDS ${IIWA_DEFAULT_TASK_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/common/embed_text.cmake
    COMMENT "Embedding robot/tasks/pick_place.yaml")
  add_custom_target(iiwa_default_task DEPENDS ${IIWA_GENERATED_APPS_DIR}/default_task.hpp)

  # Fully static: `file build/bin/iiwa-mpc` says "statically linked"; copy it to the RT machine.
  add_executable(iiwa-mpc iiwa_mpc/main.cpp iiwa_mpc/fri_transport.cpp common/alloc_count.cpp)
  add_dependencies(iiwa-mpc iiwa_default_task)
  target_include_directories(iiwa-mpc PRIVATE ${IIWA_GENERATED_APPS_DIR})
  target_link_libraries(iiwa-mpc PRIVATE iiwa_closed_loop iiwa_rt iiwa_fri CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_link_options(iiwa-mpc PRIVATE -static)

  add_executable(iiwa-robot-sim iiwa_robot_sim/main.cpp common/alloc_count.cpp)
  add_dependencies(iiwa-robot-sim iiwa_default_task)
  target_include_directories(iiwa-robot-sim PRIVATE ${IIWA_GENERATED_APPS_DIR})
  target_link_libraries(iiwa-robot-sim PRIVATE iiwa_task iiwa_sim iiwa_rt iiwa_fri CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_link_options(iiwa-robot-sim PRIVATE -static)
endif()
