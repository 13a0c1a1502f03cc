# The fault campaign (make faults, tools/faults/README.md): iiwa-fault-proxy, the fault-injecting UDP proxy
# between iiwa-robot-sim and iiwa-mpc; run_faults.py drives the campaign. The link faults' decisions are a
# library of their own (tests/faults/test_impairment.cpp).
add_library(iiwa_fault_impairment STATIC impairment.cpp)
target_include_directories(iiwa_fault_impairment PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(iiwa_fault_impairment PUBLIC iiwa_shell)

add_executable(iiwa-fault-proxy iiwa_fault_proxy.cpp wire_observer.cpp)
target_link_libraries(iiwa-fault-proxy PRIVATE iiwa_fault_impairment iiwa_shell iiwa_fri iiwa_rt iiwa14::dynamics
                                               nlohmann_json::nlohmann_json CLI11::CLI11)
