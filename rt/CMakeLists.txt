# iiwa_rt: the real-time building blocks (set-up, periodic timer, cycle measurement, cyclictest-format
# histograms, SPSC ring + log writer). No third-party dependency except pthreads; setup_json.hpp is
# an optional header for callers that already use nlohmann-json.
find_package(Threads REQUIRED)
add_library(iiwa_rt STATIC src/setup.cpp src/latency_histogram.cpp src/cyclictest_format.cpp src/cycle_stats.cpp
                           src/rusage.cpp src/isa.cpp src/cpu_set.cpp src/code_pages.cpp)
target_include_directories(iiwa_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_rt PUBLIC Threads::Threads)
