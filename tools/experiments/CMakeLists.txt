# Experiments of Kleff et al. (ICRA 2021) in simulation (tools/experiments/README.md).
# iiwa-tsid-vs-ocp: the Appendix's N = 1 OCP vs TSID comparison (the other figures only need iiwa-sim).
add_executable(iiwa-tsid-vs-ocp tsid_vs_ocp.cpp)
target_link_libraries(iiwa-tsid-vs-ocp PRIVATE iiwa_closed_loop CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(iiwa-tsid-vs-ocp PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
