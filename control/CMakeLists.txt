# Controllers behind one interface (control/controller.hpp): closed-/open-loop MPC and the TSID baseline,
# each pursuing a task (task/task.hpp). iiwa_control_config reads the controller's sections of the task
# configuration files (YAML; not for the real-time path) and builds the controller they name.
# Dependency direction: control -> solver -> dynamics, control -> task; control never includes sim.
add_library(iiwa_control STATIC src/controller.cpp src/tsid.cpp src/mpc.cpp src/task_costs.cpp src/disturbance_observer.cpp)
target_include_directories(iiwa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_control PUBLIC iiwa14::dynamics iiwa_solver iiwa_task nlohmann_json::nlohmann_json)

add_library(iiwa_control_config STATIC src/task_config.cpp src/controller_factory.cpp)
target_link_libraries(iiwa_control_config PUBLIC iiwa_control iiwa_guard iiwa_task iiwa_robots)
