# Fuzz targets: each target's source defines LLVMFuzzerTestOneInput.
#   make test : fuzz_replay_<target> replays the seed corpus (tests/fuzz/corpus/<target>/ and the
#               project's own valid inputs) with the normal compiler: CTest fuzz.replay.<target>
#   make fuzz : a clang build (build-fuzz/, -DIIWA_FUZZ=ON) links the same sources with libFuzzer,
#               ASan and UBSan into fuzz_<target> and runs each for 10^6 executions (tools/fuzz/run.sh)
set(FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(fuzz_targets fri_decoders fri_robot task_yaml problem_json codegen_frontend can_drive)
set(fuzz_libs_fri_decoders iiwa_fri)
set(fuzz_libs_fri_robot iiwa_fri GTest::gtest)  # tests/fri/loop.hpp, fixtures.hpp
set(fuzz_libs_task_yaml iiwa_sim_task)
set(fuzz_libs_problem_json iiwa_solver)
set(fuzz_libs_codegen_frontend robot_codegen_frontend)
set(fuzz_libs_can_drive iiwa_firmware)  # tests/can/fake_bus.hpp
# Valid inputs the project already has, replayed as seeds too (no copies in the corpus).
set(fuzz_extra_task_yaml ${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml)
set(fuzz_extra_problem_json ${IIWA_SHARED_DIR}/reference/reach_public.json ${IIWA_SHARED_DIR}/reference/box_public.json)
set(fuzz_extra_codegen_frontend ${CMAKE_SOURCE_DIR}/robot/iiwa14/iiwa14.urdf ${CMAKE_SOURCE_DIR}/tests/robots/testarm/testarm.urdf)

foreach(t ${fuzz_targets})
  list(GET fuzz_libs_${t} 0 first_lib)
  if(NOT TARGET ${first_lib})
    continue()
  endif()
  if(IIWA_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${t} PRIVATE ${fuzz_libs_${t}})
  endif()
  add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${t} PRIVATE ${fuzz_libs_${t}})
  add_test(NAME fuzz.replay.${t} COMMAND fuzz_replay_${t} ${FUZZ_CORPUS}/${t} ${fuzz_extra_${t}})
  set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()

if(TARGET iiwa_fri)
  add_executable(fuzz_make_seeds make_seeds.cpp)
  target_link_libraries(fuzz_make_seeds PRIVATE iiwa_fri GTest::gtest)
endif()
