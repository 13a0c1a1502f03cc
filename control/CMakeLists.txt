# Controllers behind one interface (control/controller.hpp): closed-/open-loop MPC and the TSID baseline;
# iiwa_task reads the task configuration files (YAML; not for the real-time path).
add_library(iiwa_control STATIC src/tsid.cpp src/mpc.cpp)
target_include_directories(iiwa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_control PUBLIC iiwa14::dynamics iiwa_solver)

add_library(iiwa_task STATIC src/task_config.cpp)
# The static archive, so that the fully static iiwa-mpc can link it (Debian's yaml-cpp target is the .so).
find_library(IIWA_YAML_CPP_STATIC NAMES libyaml-cpp.a)
if(IIWA_YAML_CPP_STATIC)
  target_link_libraries(iiwa_task PUBLIC iiwa_control iiwa_sim PRIVATE ${IIWA_YAML_CPP_STATIC})
  target_include_directories(iiwa_task PRIVATE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
else()
  target_link_libraries(iiwa_task PUBLIC iiwa_control iiwa_sim PRIVATE yaml-cpp)
endif()
