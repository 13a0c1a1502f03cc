# Jitter measurement: the standalone real-time probe (the rt/ loop with a synthetic load) and the
# cyclictest-format histogram summariser used by compare_cyclictest.sh for both tools' output.
add_executable(iiwa-rt-probe iiwa_rt_probe.cpp)
target_link_libraries(iiwa-rt-probe PRIVATE iiwa_rt iiwa_shell nlohmann_json::nlohmann_json CLI11::CLI11)

add_executable(iiwa-rt-hist iiwa_rt_hist.cpp)
target_link_libraries(iiwa-rt-hist PRIVATE iiwa_rt iiwa_shell nlohmann_json::nlohmann_json CLI11::CLI11)
