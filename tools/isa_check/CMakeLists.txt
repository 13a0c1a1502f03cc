# iiwa-isa-check: the dynamics' and the controller's outputs on fixed inputs for one ISA path; the test
# tests/isa/compare_paths.py runs it on both paths of the same binary (cmake/isa_paths.cmake).
add_executable(iiwa-isa-check iiwa_isa_check.cpp)
target_link_libraries(iiwa-isa-check PRIVATE iiwa_control_config iiwa_sim iiwa_rt iiwa_shell iiwa14::dynamics)
target_compile_definitions(iiwa-isa-check PRIVATE IIWA_DEFAULT_TASK="${CMAKE_SOURCE_DIR}/robot/tasks/pick_place.yaml")
if(IIWA_STATIC_APPS)
  target_link_options(iiwa-isa-check PRIVATE -static)
endif()
iiwa_isa_program(iiwa-isa-check)
