# The timing analysis (make wcet; tools/wcet/README.md): iiwa-wcet, static like the deployable programs.
add_executable(iiwa-wcet iiwa_wcet.cpp)
target_link_libraries(iiwa-wcet PRIVATE iiwa_control_config iiwa_sim iiwa_rt iiwa_shell nlohmann_json::nlohmann_json CLI11::CLI11)
if(IIWA_STATIC_APPS)  # sanitizer builds link dynamically
  target_link_options(iiwa-wcet PRIVATE -static)
endif()
iiwa_isa_program(iiwa-wcet)
