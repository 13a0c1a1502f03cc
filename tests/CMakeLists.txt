# The test suite (make test): GoogleTest binaries registered with CTest.
include(GoogleTest)

# The tests that load the whole host (faults.reduced: three SCHED_FIFO processes per trial; wcet.smoke:
# stress-ng on the other CPUs) claim every CPU but one (PROCESSORS; CTest caps it at -j) and the lock of
# the two-process tests (RESOURCE_LOCK rt_programs): beside them runs at most one other test, never
# another real-time one. Their COST starts them while the kernel fetch and hil.plan hold the other slot:
# the VM's one busy qemu thread, which SCHED_FIFO preempts and whose guest clock counts instructions.
# Without the VM tests (-LE hil) the test beside them is an ordinary one.
cmake_host_system_information(RESULT iiwa_host_cpus QUERY NUMBER_OF_LOGICAL_CORES)
math(EXPR IIWA_WHOLE_HOST_PROCESSORS "${iiwa_host_cpus} - 1")
if(IIWA_WHOLE_HOST_PROCESSORS LESS 1)
  set(IIWA_WHOLE_HOST_PROCESSORS 1)
endif()

add_library(test_support STATIC support/alloc_counter.cpp)
target_include_directories(test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

# --- generated dynamics: iiwa14 and the generator on a second URDF -------------------------
robot_codegen(testarm_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/robots/testarm/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/robots/testarm/testarm.urdf
  NAMESPACE testarm)

add_executable(test_iiwa_dynamics dynamics/test_iiwa_dynamics.cpp)
target_link_libraries(test_iiwa_dynamics PRIVATE iiwa14::dynamics test_support GTest::gtest_main)
gtest_discover_tests(test_iiwa_dynamics)

add_executable(test_arm_dynamics dynamics/test_arm_dynamics.cpp)
target_link_libraries(test_arm_dynamics PRIVATE panda::dynamics ur5::dynamics GTest::gtest_main)
gtest_discover_tests(test_arm_dynamics)

add_executable(test_testarm dynamics/test_testarm.cpp)
target_include_directories(test_testarm PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(test_testarm PRIVATE testarm::dynamics ${urdfdom_LIBRARIES} GTest::gtest_main)
target_compile_definitions(test_testarm PRIVATE TESTARM_URDF="${CMAKE_CURRENT_SOURCE_DIR}/robots/testarm/testarm.urdf")
gtest_discover_tests(test_testarm)

robot_codegen(tree9_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/robots/tree9/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/robots/tree9/tree9.urdf
  NAMESPACE tree9)
add_executable(test_tree9 dynamics/test_tree9.cpp)
target_link_libraries(test_tree9 PRIVATE tree9::dynamics GTest::gtest_main)
gtest_discover_tests(test_tree9)

# --- mimic joints that follow a moving joint: the reduced system ----------------------------
# mimic7: the iiwa's chain with A7 following A6; panda_fingers: the Panda (URDF unedited) with its fingers
# moving, panda_finger_joint2 a mimic of panda_finger_joint1 on another branch of the hand.
robot_codegen(mimic7_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/robots/mimic7/robot.yaml
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/robots/mimic7/mimic7.urdf
  NAMESPACE mimic7)
robot_codegen(panda_fingers_dynamics
  CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/robots/panda_fingers/robot.yaml
  URDF ${CMAKE_SOURCE_DIR}/robot/panda/panda.urdf
  NAMESPACE panda_fingers)
add_executable(test_mimic dynamics/test_mimic.cpp)
target_link_libraries(test_mimic PRIVATE mimic7::dynamics panda_fingers::dynamics test_support GTest::gtest_main)
gtest_discover_tests(test_mimic)

# The checker (robot-dyncheck's source) bound to these two robots, on their Pinocchio 3.7 references
# (tools/dyncheck/reference/ wrote them; CI has no Pinocchio).
set(DYNCHECK_INCLUDES "#include <mimic7/dynamics.hpp>\n#include <panda_fingers/dynamics.hpp>\n")
set(DYNCHECK_FOR_EACH "X(mimic7) X(panda_fingers) ")
configure_file(${CMAKE_SOURCE_DIR}/tools/dyncheck/dyncheck_robots.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/mimic_dyncheck/dyncheck_robots.hpp @ONLY)
add_executable(test-robots-dyncheck ${CMAKE_SOURCE_DIR}/tools/dyncheck/robot_dyncheck.cpp)
target_include_directories(test-robots-dyncheck PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/mimic_dyncheck)
target_link_libraries(test-robots-dyncheck PRIVATE mimic7::dynamics panda_fingers::dynamics iiwa_shell
  nlohmann_json::nlohmann_json CLI11::CLI11)
add_test(NAME dyncheck_mimic7_pinocchio
  COMMAND test-robots-dyncheck --robot mimic7 ${CMAKE_CURRENT_SOURCE_DIR}/robots/mimic7/mimic7_pinocchio.json)
add_test(NAME dyncheck_panda_fingers_pinocchio
  COMMAND test-robots-dyncheck --robot panda_fingers
  ${CMAKE_CURRENT_SOURCE_DIR}/robots/panda_fingers/panda_fingers_pinocchio.json)

# --- the generator and the checker as programs ---------------------------------------------
add_executable(test_codegen codegen/test_codegen.cpp)
target_link_libraries(test_codegen PRIVATE GTest::gtest_main)
add_dependencies(test_codegen robot-codegen iiwa14_dynamics)
target_compile_definitions(test_codegen PRIVATE
  ROBOT_CODEGEN_EXE="$<TARGET_FILE:robot-codegen>"
  IIWA_CONFIG="${CMAKE_SOURCE_DIR}/robot/iiwa14/robot.yaml"
  IIWA_GENERATED_DIR="${CMAKE_BINARY_DIR}/generated/iiwa14"
  IIWA_LANE_WIDTH="${ROBOT_CODEGEN_LANE_WIDTH}"
  SHARED_IIWA_URDF="${IIWA_SHARED_DIR}/robot/iiwa14.urdf"
  ROBOT_DIR="${CMAKE_SOURCE_DIR}/robot")
gtest_discover_tests(test_codegen)

add_executable(test_dyncheck_cli codegen/test_dyncheck_cli.cpp)
target_link_libraries(test_dyncheck_cli PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
add_dependencies(test_dyncheck_cli robot-dyncheck)
target_compile_definitions(test_dyncheck_cli PRIVATE
  DYNCHECK_EXE="$<TARGET_FILE:robot-dyncheck>"
  DYNCHECK_ALIAS="$<TARGET_FILE_DIR:robot-dyncheck>/iiwa-dyncheck"
  REFERENCE_DIR="${IIWA_SHARED_DIR}/reference")
gtest_discover_tests(test_dyncheck_cli)

# The checker as users run it on each robot's reference file: exit 0 iff every error <= 1e-9.
add_test(NAME dyncheck_pinocchio_public
  COMMAND robot-dyncheck --robot iiwa14 ${IIWA_SHARED_DIR}/reference/iiwa14_pinocchio_public.json)
add_test(NAME dyncheck_panda_pinocchio_public
  COMMAND robot-dyncheck --robot panda ${IIWA_SHARED_DIR}/reference/panda_pinocchio_public.json)
add_test(NAME dyncheck_ur5_pinocchio_public
  COMMAND robot-dyncheck --robot ur5 ${IIWA_SHARED_DIR}/reference/ur5_pinocchio_public.json)

if(IIWA_BUILD_SOLVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/solver/CMakeLists.txt)
  add_subdirectory(solver)
endif()

# --- the simulated robot --------------------------------------------------------------------
if(TARGET iiwa_sim)
  add_executable(test_robot_sim sim/test_robot_sim.cpp sim/test_safety_monitor.cpp sim/test_plant.cpp sim/test_registry.cpp)
  target_link_libraries(test_robot_sim PRIVATE iiwa_sim iiwa_solver iiwa14::dynamics panda::dynamics ur5::dynamics test_support GTest::gtest_main)
  gtest_discover_tests(test_robot_sim)
endif()

# --- the task -------------------------------------------------------------------------------
add_executable(test_task task/test_task.cpp)
target_link_libraries(test_task PRIVATE iiwa_task GTest::gtest_main)
gtest_discover_tests(test_task)

# --- controllers ----------------------------------------------------------------------------
if(TARGET iiwa_control)
  add_executable(test_control control/test_tsid.cpp control/test_velocity_estimator.cpp control/test_disturbance_observer.cpp)
  target_link_libraries(test_control PRIVATE iiwa_control iiwa_sim test_support GTest::gtest_main)
  gtest_discover_tests(test_control)

  add_executable(test_guard safety/test_command_guard.cpp)
  target_link_libraries(test_guard PRIVATE iiwa_guard iiwa_sim test_support GTest::gtest_main)
  gtest_discover_tests(test_guard)

  add_executable(test_mpc control/test_mpc.cpp control/test_mpc_observer.cpp control/test_mpc_rti.cpp control/test_task_config.cpp control/test_task_costs.cpp)
  target_link_libraries(test_mpc PRIVATE iiwa_control_config iiwa_sim test_support GTest::gtest_main)
  target_compile_definitions(test_mpc PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml"
    PANDA_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/panda_pick_place.yaml"
    UR5_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/ur5_pick_place.yaml")
  gtest_discover_tests(test_mpc)

  add_executable(test_mpc_threads control/test_mpc_threads.cpp)
  target_link_libraries(test_mpc_threads PRIVATE iiwa_control_config iiwa_sim test_support GTest::gtest_main)
  target_compile_definitions(test_mpc_threads PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
  gtest_discover_tests(test_mpc_threads)
endif()
if(TARGET iiwa_sim_task)
  add_executable(test_sim_task control/test_sim_task.cpp)
  target_link_libraries(test_sim_task PRIVATE iiwa_sim_task GTest::gtest_main)
  target_compile_definitions(test_sim_task PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
  gtest_discover_tests(test_sim_task)
endif()
if(TARGET iiwa_loop)
  add_subdirectory(loop)
endif()
if(TARGET iiwa_closed_loop)
  add_executable(test_closed_loop control/test_closed_loop.cpp)
  target_link_libraries(test_closed_loop PRIVATE iiwa_closed_loop GTest::gtest_main)
  target_compile_definitions(test_closed_loop PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml"
    PANDA_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/panda_pick_place.yaml"
    UR5_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/ur5_pick_place.yaml")
  gtest_discover_tests(test_closed_loop)
endif()
if(TARGET iiwa-sim)
  add_executable(test_iiwa_sim_cli control/test_iiwa_sim_cli.cpp)
  target_link_libraries(test_iiwa_sim_cli PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
  add_dependencies(test_iiwa_sim_cli iiwa-sim)
  target_compile_definitions(test_iiwa_sim_cli PRIVATE IIWA_SIM_EXE="$<TARGET_FILE:iiwa-sim>"
    IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml"
    IIWA_REACH_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/reach.yaml"
    PANDA_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/panda_pick_place.yaml"
    UR5_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/ur5_pick_place.yaml")
  gtest_discover_tests(test_iiwa_sim_cli)
endif()

# --- the bounded real-time path (tools/wcet/README.md) ------------------------------------------
if(TARGET iiwa_control_config AND TARGET iiwa_fri)
  add_subdirectory(wcet)
endif()

# --- the drive bus: protocol, budget, firmware, master (host side, no SocketCAN) -------------
if(TARGET iiwa_firmware AND TARGET iiwa_loop_can AND TARGET iiwa_sim_drives)
  add_subdirectory(can)
endif()

# --- the FRI library ------------------------------------------------------------------------
if(TARGET iiwa_fri)
  add_subdirectory(fri)
endif()

# --- the real-time library and the jitter probe -------------------------------------------
if(TARGET iiwa_rt)
  add_subdirectory(rt)
endif()

# --- the real-time programs as processes (iiwa-mpc, iiwa-robot-sim) ---------------------------
if(TARGET iiwa-mpc AND TARGET iiwa-robot-sim AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()

# --- the programs' two ISA paths (cmake/isa_paths.cmake; CTest label "isa") ------------------
if(IIWA_ISA_PATHS_ACTIVE AND TARGET iiwa-isa-check)
  add_subdirectory(isa)
endif()

# --- the fault campaign: the proxy's link faults (faults.Impairment*) and the reduced campaign (faults.reduced)
if(TARGET iiwa-fault-proxy AND TARGET iiwa-mpc AND TARGET iiwa-robot-sim)
  add_subdirectory(faults)
endif()

# --- the PREEMPT_RT target in a VM (tools/hil/, make hil; CTest label "hil") --------------------
if(TARGET iiwa-mpc AND TARGET iiwa-robot-sim AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hil/CMakeLists.txt)
  add_subdirectory(hil)
endif()

# --- the bench summary's tables and verdicts on made-up medians (tools/bench_summary.py) ---------
add_test(NAME bench.Summary COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/test_bench_summary.py)

# --- fuzz targets: corpus replay in make test, libFuzzer runs in make fuzz --------------------
add_subdirectory(fuzz)
