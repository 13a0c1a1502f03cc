# iiwa-bench: every benchmark of the project in one Google Benchmark binary (make bench).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(iiwa-bench ${bench_sources})
target_link_libraries(iiwa-bench PRIVATE iiwa14::dynamics benchmark::benchmark_main)
if(TARGET iiwa_solver)
  target_link_libraries(iiwa-bench PRIVATE iiwa_solver)
endif()
