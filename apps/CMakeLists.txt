# Programs built on the libraries, and what only programs need:
#   support/      : the task file as programs read it (controller + simulator sections, the built-in
#                   pick_place.yaml), the heap-allocation counter of the real-time programs
#   closed_loop/  : the simulated closed loop and its scoring (iiwa-sim, tests, tools); not in iiwa-mpc
#   iiwa_sim/, iiwa_mpc/, iiwa_robot_sim/ : the programs
# The built-in task config: a program must run on a machine without this source tree.
set(IIWA_DEFAULT_TASK_FILE ${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml)
set(IIWA_GENERATED_APPS_DIR ${CMAKE_BINARY_DIR}/generated/apps)
add_custom_command(
  OUTPUT ${IIWA_GENERATED_APPS_DIR}/default_task.hpp
  COMMAND ${CMAKE_COMMAND} -DIN=${IIWA_DEFAULT_TASK_FILE} -DOUT=${IIWA_GENERATED_APPS_DIR}/default_task.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/support/embed_text.cmake
  DEPENDS ${IIWA_DEFAULT_TASK_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/support/embed_text.cmake
  COMMENT "Embedding robot/tasks/pick_place.yaml")

add_library(iiwa_app_task STATIC support/sim_task.cpp ${IIWA_GENERATED_APPS_DIR}/default_task.hpp)
target_include_directories(iiwa_app_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support PRIVATE ${IIWA_GENERATED_APPS_DIR})
target_link_libraries(iiwa_app_task PUBLIC iiwa_control_config iiwa_sim)

# Heap-allocation counting for the real-time programs: the linker wraps the allocator's entry points.
add_library(iiwa_heap_count STATIC support/heap_count.cpp)
target_include_directories(iiwa_heap_count PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_options(iiwa_heap_count INTERFACE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=aligned_alloc -Wl,--wrap=posix_memalign
  -Wl,--wrap=memalign -Wl,--wrap=valloc -Wl,--wrap=pvalloc)

add_library(iiwa_closed_loop STATIC closed_loop/src/closed_loop.cpp)
target_include_directories(iiwa_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)
target_link_libraries(iiwa_closed_loop PUBLIC iiwa_app_task iiwa_loop_sim)

add_executable(iiwa-sim iiwa_sim/main.cpp)
target_link_libraries(iiwa-sim PRIVATE iiwa_closed_loop CLI11::CLI11 nlohmann_json::nlohmann_json)

# --- the real-time programs: fully static (`file build/bin/iiwa-mpc` says "statically linked"; copy
# them to the RT machine). iiwa-mpc links the controller, the loop and its transports, no scoring.
if(TARGET iiwa_loop_fri)
  add_executable(iiwa-mpc iiwa_mpc/main.cpp)
  target_link_libraries(iiwa-mpc PRIVATE iiwa_app_task iiwa_loop_fri iiwa_loop_sim iiwa_loop_can
                                         iiwa_can_socket iiwa_heap_count
                                         CLI11::CLI11 nlohmann_json::nlohmann_json)
  if(IIWA_STATIC_APPS)
    target_link_options(iiwa-mpc PRIVATE -static)
  endif()

  add_executable(iiwa-robot-sim iiwa_robot_sim/main.cpp)
  target_link_libraries(iiwa-robot-sim PRIVATE iiwa_app_task iiwa_loop_sim iiwa_fri iiwa_heap_count
                                               CLI11::CLI11 nlohmann_json::nlohmann_json)
  if(IIWA_STATIC_APPS)
    target_link_options(iiwa-robot-sim PRIVATE -static)
  endif()
endif()

# --- the arm behind the drive bus: seven drive firmware instances around the simulated arm (sim/drive_plant.hpp).
add_executable(iiwa-drive-sim iiwa_drive_sim/main.cpp)
target_link_libraries(iiwa-drive-sim PRIVATE iiwa_sim_drives iiwa_firmware iiwa_can_socket iiwa_app_task iiwa_loop
                                             iiwa_heap_count CLI11::CLI11 nlohmann_json::nlohmann_json)
if(IIWA_STATIC_APPS)  # static like the controller (the HIL VM runs it); sanitizer builds link dynamically
  target_link_options(iiwa-drive-sim PRIVATE -static)
endif()
