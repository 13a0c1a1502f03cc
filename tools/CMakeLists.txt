# Command-line tools: the reference checker, jitter tools, the fault campaign, the paper's experiments.
# robot-dyncheck takes every generated robot (IIWA_ROBOTS, robot/CMakeLists.txt); iiwa-dyncheck is its
# alias (a symbolic link: --robot defaults to iiwa14).
set(DYNCHECK_INCLUDES "")
set(DYNCHECK_FOR_EACH "")
set(dyncheck_libs)
foreach(r ${IIWA_ROBOTS})
  string(APPEND DYNCHECK_INCLUDES "#include <${r}/dynamics.hpp>\n")
  string(APPEND DYNCHECK_FOR_EACH "X(${r}) ")
  list(APPEND dyncheck_libs ${r}::dynamics)
endforeach()
configure_file(dyncheck/dyncheck_robots.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/dyncheck/dyncheck_robots.hpp @ONLY)
add_executable(robot-dyncheck dyncheck/robot_dyncheck.cpp)
target_include_directories(robot-dyncheck PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/dyncheck)
target_link_libraries(robot-dyncheck PRIVATE ${dyncheck_libs} iiwa_shell nlohmann_json::nlohmann_json CLI11::CLI11)
add_custom_command(TARGET robot-dyncheck POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink robot-dyncheck $<TARGET_FILE_DIR:robot-dyncheck>/iiwa-dyncheck
  VERBATIM)

if(TARGET iiwa_rt)
  add_subdirectory(jitter)   # iiwa-rt-probe, iiwa-rt-hist, compare_cyclictest.sh
endif()
if(TARGET iiwa_fri AND TARGET iiwa_rt)
  add_subdirectory(faults)   # iiwa-fault-proxy and the fault campaign (make faults)
endif()
if(TARGET iiwa_closed_loop)
  add_subdirectory(experiments)  # iiwa-tsid-vs-ocp and the paper's experiments (make experiments)
endif()
if(TARGET iiwa_control AND TARGET iiwa_sim AND TARGET iiwa_shell)
  add_subdirectory(wcet)     # iiwa-wcet and the timing analysis (make wcet)
  add_subdirectory(isa_check)  # iiwa-isa-check: the two ISA paths' outputs (tests/isa)
endif()
