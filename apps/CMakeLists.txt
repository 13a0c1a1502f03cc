# The programs, and what only programs need:
#   shell/          : what every program shares (options, stop signals, exit codes, report writer, parsers,
#                     the task file with the built-in robot/tasks/pick_place.yaml, the heap counter)
#   closed_loop/    : the simulated closed loop and its scoring (iiwa-sim, tests, tools/experiments)
#   iiwa_mpc/       : the controller program and iiwa-mpc, the deployable binary (FRI, drive bus)
#   bringup/        : iiwa-mpc-bringup, the same program with the in-process arm and fault injection
#   iiwa_sim/, iiwa_robot_sim/, iiwa_drive_sim/ : the simulators
add_subdirectory(shell)

add_library(iiwa_closed_loop STATIC closed_loop/src/closed_loop.cpp)
target_include_directories(iiwa_closed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop/include)
target_link_libraries(iiwa_closed_loop PUBLIC iiwa_sim_task iiwa_loop_sim)

add_executable(iiwa-sim iiwa_sim/main.cpp)
target_link_libraries(iiwa-sim PRIVATE iiwa_closed_loop iiwa_shell)
iiwa_isa_program(iiwa-sim)

# --- the real-time programs: fully static (`file build/bin/iiwa-mpc` says "statically linked"; copy
# them to the RT machine). iiwa-mpc links the controller, the loop, its two transports and the shell:
# no simulator, no fault injection (tests/apps/test_apps_cli.cpp, AppsCli.DeployableMpcHasNoBringUpCode, checks its link line, symbols and options).
function(iiwa_static_program target)
  if(IIWA_STATIC_APPS)  # sanitizer builds link dynamically
    target_link_options(${target} PRIVATE -static)
  endif()
  iiwa_isa_program(${target})
endfunction()

if(TARGET iiwa_loop_fri)
  add_library(iiwa_controller_program STATIC iiwa_mpc/program.cpp iiwa_mpc/report.cpp iiwa_mpc/transports.cpp
    iiwa_mpc/can_bus_config.cpp)
  target_link_libraries(iiwa_controller_program PUBLIC iiwa_shell iiwa_loop_fri iiwa_loop_can_socket iiwa_heap_count)

  add_executable(iiwa-mpc iiwa_mpc/main.cpp)
  target_link_libraries(iiwa-mpc PRIVATE iiwa_controller_program)
  iiwa_static_program(iiwa-mpc)

  add_executable(iiwa-mpc-bringup bringup/main.cpp bringup/fault_hooks.cpp)
  target_link_libraries(iiwa-mpc-bringup PRIVATE iiwa_controller_program iiwa_sim_task iiwa_loop_sim)
  iiwa_static_program(iiwa-mpc-bringup)

  add_executable(iiwa-robot-sim iiwa_robot_sim/main.cpp)
  target_link_libraries(iiwa-robot-sim PRIVATE iiwa_sim_task iiwa_loop_sim iiwa_fri iiwa_heap_count)
  iiwa_static_program(iiwa-robot-sim)
endif()

# --- the arm behind the drive bus: seven drive firmware instances around the simulated arm (sim/drive_plant.hpp).
add_executable(iiwa-drive-sim iiwa_drive_sim/main.cpp)
target_link_libraries(iiwa-drive-sim PRIVATE iiwa_sim_drives iiwa_firmware iiwa_can_socket iiwa_sim_task iiwa_heap_count)
iiwa_static_program(iiwa-drive-sim)
