# iiwa_task: the task as data and interface (task.hpp; the paper's pick-and-place, pick_place.hpp; reach and hold, reach.hpp), its
# arrivals metric, and the strict reader of task files (config_reader.hpp, task_reader.hpp). Eigen and
# yaml-cpp only: the controllers read the task through task.hpp, the solver knows none.
add_library(iiwa_task STATIC src/pick_place.cpp src/reach.cpp src/arrivals.cpp src/config_reader.cpp src/task_reader.cpp)
target_include_directories(iiwa_task PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
# The static archive, so that the fully static programs can link it (Debian's yaml-cpp target is the .so).
find_library(IIWA_YAML_CPP_STATIC NAMES libyaml-cpp.a)
if(IIWA_YAML_CPP_STATIC)
  target_link_libraries(iiwa_task PUBLIC Eigen3::Eigen ${IIWA_YAML_CPP_STATIC})
else()
  target_link_libraries(iiwa_task PUBLIC Eigen3::Eigen yaml-cpp)
endif()
