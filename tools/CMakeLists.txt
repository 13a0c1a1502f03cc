# Command-line tools: the reference checker (and, later, experiments and reports).
add_executable(iiwa-dyncheck dyncheck/iiwa_dyncheck.cpp)
target_link_libraries(iiwa-dyncheck PRIVATE iiwa14::dynamics nlohmann_json::nlohmann_json CLI11::CLI11)

if(TARGET iiwa_rt)
  add_subdirectory(jitter)   # iiwa-rt-probe, iiwa-rt-hist, compare_cyclictest.sh
endif()
