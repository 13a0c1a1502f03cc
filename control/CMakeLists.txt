# Controllers behind one interface (control/controller.hpp): closed-/open-loop MPC and the TSID baseline,
# the command guard between a controller and the wire; iiwa_task reads the controller's sections of the
# task configuration files (YAML; not for the real-time path) and builds the controller they name.
# Dependency direction: control -> solver -> dynamics; control never includes sim.
add_library(iiwa_control STATIC src/controller.cpp src/tsid.cpp src/mpc.cpp src/command_guard.cpp)
target_include_directories(iiwa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_control PUBLIC iiwa14::dynamics iiwa_solver iiwa_safety)

add_library(iiwa_task STATIC src/config_reader.cpp src/task_config.cpp src/controller_factory.cpp)
# The static archive, so that the fully static iiwa-mpc can link it (Debian's yaml-cpp target is the .so).
find_library(IIWA_YAML_CPP_STATIC NAMES libyaml-cpp.a)
target_include_directories(iiwa_task PUBLIC $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
if(IIWA_YAML_CPP_STATIC)
  target_link_libraries(iiwa_task PUBLIC iiwa_control ${IIWA_YAML_CPP_STATIC})
else()
  target_link_libraries(iiwa_task PUBLIC iiwa_control yaml-cpp)
endif()
