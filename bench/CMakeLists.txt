# iiwa-bench: every benchmark of the project in one Google Benchmark binary (make bench).
set(bench_sources bench_main.cpp bench_dynamics.cpp bench_robots.cpp)
if(TARGET iiwa_solver)
  list(APPEND bench_sources bench_solver.cpp)
endif()
add_executable(iiwa-bench ${bench_sources})
iiwa_isa_program(iiwa-bench)  # make bench measures the deployable paths (--isa avx512|avx2)
target_link_libraries(iiwa-bench PRIVATE iiwa14::dynamics panda::dynamics ur5::dynamics benchmark::benchmark iiwa_rt)  # rt: code_pages
if(TARGET iiwa_solver)
  target_link_libraries(iiwa-bench PRIVATE iiwa_solver iiwa_control iiwa_rt)  # rt: the one percentile definition
  target_compile_definitions(iiwa-bench PRIVATE
    IIWA_REACH_REFERENCE="${IIWA_SHARED_DIR}/reference/reach_public.json"
    IIWA_BOX_REFERENCE="${IIWA_SHARED_DIR}/reference/box_public.json")
endif()
if(TARGET iiwa_control_config)  # the controller's tick on the simulated arm
  target_sources(iiwa-bench PRIVATE bench_mpc.cpp)
  target_link_libraries(iiwa-bench PRIVATE iiwa_control_config iiwa_sim iiwa_rt)
  target_compile_definitions(iiwa-bench PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml"
    PANDA_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/panda_pick_place.yaml"
    UR5_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/ur5_pick_place.yaml")
endif()
