# The fault campaign, reduced (CTest label "faults"): tools/faults/run_faults.py with one trial of a few
# classes that exercise each part of it (the proxy's loss, burst, corruption and renumbering, a robot
# process restart, the controller's test hook), so that the proxy, the driver and the reactions they check
# cannot rot. It fails when a class misses its target, as `make faults` does. Three processes with
# SCHED_FIFO per trial: every CPU but one and the rt_programs lock (tests/CMakeLists.txt). ~50 s: in the
# normal suite (ctest -LE faults skips it). Ports 30700.. (the program tests use 30300..). The robot
# enforces its limits, as in `make faults`: a safety stop misses the target. The controller runs 6 s, i.e.
# 4 s after the faults end: this VM stalls the processes by itself (the campaign's baseline class, no fault,
# shows quality drops in about half of its trials when the host is busy), and a CI run failed at 4 s (1.8 s
# after the faults) when such stalls kept one trial from 300 ms of uninterrupted commanding. A class that
# misses `recovered` names what the trial did.
add_test(NAME faults.reduced
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tools/faults/run_faults.py
          --bin $<TARGET_FILE_DIR:iiwa-mpc> --out ${CMAKE_BINARY_DIR}/faults-test
          --trials 1 --client-duration 6 --base-port 30700
          --classes loss_1pct,burst_c2r_10,corrupt_2pct_fri2.7,robot_counter_restart,robot_restart,solver_nan,compute_stall_20ms)
set_tests_properties(faults.reduced PROPERTIES LABELS faults TIMEOUT 240 COST 5000
  PROCESSORS ${IIWA_WHOLE_HOST_PROCESSORS} RESOURCE_LOCK rt_programs)

# The proxy's link faults as a unit (tools/faults/impairment.hpp): the spec parser, windows, directions,
# burst lengths, rates.
include(GoogleTest)
add_executable(test_fault_impairment test_impairment.cpp)
target_link_libraries(test_fault_impairment PRIVATE iiwa_fault_impairment GTest::gtest_main)
gtest_discover_tests(test_fault_impairment TEST_PREFIX "faults.")
