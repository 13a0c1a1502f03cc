# The fault campaign (make faults, tools/faults/README.md): iiwa-fault-proxy, the fault-injecting UDP proxy
# between iiwa-robot-sim and iiwa-mpc; run_faults.py drives the campaign.
add_executable(iiwa-fault-proxy iiwa_fault_proxy.cpp impairment.cpp wire_observer.cpp)
target_link_libraries(iiwa-fault-proxy PRIVATE iiwa_fri iiwa_rt iiwa14::dynamics nlohmann_json::nlohmann_json CLI11::CLI11)
