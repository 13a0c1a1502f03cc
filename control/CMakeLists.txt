# Controllers behind one interface (control/controller.hpp): TSID baseline (and the MPCs, issue 4).
add_library(iiwa_control STATIC src/tsid.cpp)
target_include_directories(iiwa_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iiwa_control PUBLIC iiwa14::dynamics)
