# The generator: URDF (urdfdom) -> fixed-size C++ dynamics. See src/main.cpp for the stages.
# Its front end (robot.yaml + URDF -> KinematicTree) is a library of its own: the fuzz targets use it.
# A path sub-build (cmake/isa_paths.cmake) runs the main build's generator: the build machine need not
# run code compiled for the path's ISA.
if(IIWA_CODEGEN_COMMAND)
  set(ROBOT_CODEGEN ${IIWA_CODEGEN_COMMAND})
else()
  add_library(robot_codegen_frontend STATIC src/robot_config.cpp src/kinematic_tree.cpp src/mass_check.cpp)
  target_include_directories(robot_codegen_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(robot_codegen_frontend PUBLIC ${urdfdom_LIBRARIES} tinyxml2 yaml-cpp Eigen3::Eigen)
  add_executable(robot-codegen
    src/main.cpp
    src/code_writer.cpp
    src/emit_header.cpp
    src/emit_detail.cpp
    src/emit_passes.cpp
    src/emit_kinematics.cpp
    src/emit_dynamics.cpp
    src/emit_derivatives.cpp
    src/emit_lane_passes.cpp
    src/emit_node.cpp
    src/emit_mimic.cpp
    src/emit_local_frame.cpp)
  target_link_libraries(robot-codegen PRIVATE robot_codegen_frontend CLI11::CLI11)
  set(ROBOT_CODEGEN robot-codegen)
endif()
set(ROBOT_CODEGEN ${ROBOT_CODEGEN} PARENT_SCOPE)

# The spatial-algebra header the generated code includes.
add_library(rbd_runtime INTERFACE)
target_include_directories(rbd_runtime INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(rbd_runtime INTERFACE Eigen3::Eigen)

set(ROBOT_CODEGEN_SOURCES
  src/model_detail.hpp src/lane_passes.hpp src/kinematics.cpp src/rnea.cpp src/crba.cpp src/minv.cpp src/aba.cpp
  src/rnea_derivatives.cpp src/aba_derivatives.cpp src/node_derivatives.cpp)
set(ROBOT_CODEGEN_SOURCES ${ROBOT_CODEGEN_SOURCES} PARENT_SCOPE)

# The lane passes' pack width: 8 doubles where the target ISA (-march=${IIWA_ISA}) has AVX-512, else 4.
# rbd/lanes.hpp decides by the same __AVX512F__, and the generated code static_asserts that they agree.
include(CheckCXXSourceCompiles)
string(MAKE_C_IDENTIFIER "IIWA_HAS_AVX512_${IIWA_ISA}" avx512_var)
set(CMAKE_REQUIRED_FLAGS "-march=${IIWA_ISA}")
check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() { return 0; }" ${avx512_var})
unset(CMAKE_REQUIRED_FLAGS)
if(${avx512_var})
  set(ROBOT_CODEGEN_LANE_WIDTH 8)
else()
  set(ROBOT_CODEGEN_LANE_WIDTH 4)
endif()
set(ROBOT_CODEGEN_LANE_WIDTH ${ROBOT_CODEGEN_LANE_WIDTH} PARENT_SCOPE)
message(STATUS "robot-codegen: lane passes with packs of ${ROBOT_CODEGEN_LANE_WIDTH} doubles (-march=${IIWA_ISA})")

# robot_codegen(<target> CONFIG <robot.yaml> URDF <file.urdf> NAMESPACE <ns>)
# Generates the robot's code at build time (regenerated when the URDF, the config or the
# generator change) and builds it into the static library <target>, alias <ns>::dynamics.
function(robot_codegen target)
  cmake_parse_arguments(RC "" "CONFIG;URDF;NAMESPACE" "" ${ARGN})
  set(out ${CMAKE_BINARY_DIR}/generated/${RC_NAMESPACE})
  set(header ${out}/include/${RC_NAMESPACE}/dynamics.hpp)
  set(outputs ${header})
  set(sources)
  foreach(s ${ROBOT_CODEGEN_SOURCES})
    list(APPEND outputs ${out}/${s})
    if(s MATCHES "\\.cpp$")
      list(APPEND sources ${out}/${s})
    endif()
  endforeach()
  file(RELATIVE_PATH rel_config ${CMAKE_SOURCE_DIR} ${RC_CONFIG})
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${ROBOT_CODEGEN} --config ${RC_CONFIG} --out ${out} --label ${rel_config} --lane-width ${ROBOT_CODEGEN_LANE_WIDTH}
    DEPENDS ${ROBOT_CODEGEN} ${RC_CONFIG} ${RC_URDF}
    COMMENT "robot-codegen: generating ${RC_NAMESPACE} dynamics from ${rel_config}"
    VERBATIM)
  add_library(${target} STATIC ${sources})
  if(IIWA_DYNAMICS_LAUNCHER)  # clang++ where the project's compiler is GCC (cmake/dynamics_compiler.cmake)
    set_target_properties(${target} PROPERTIES CXX_COMPILER_LAUNCHER "${IIWA_DYNAMICS_LAUNCHER}")
  endif()
  target_include_directories(${target} PUBLIC ${out}/include PRIVATE ${out}/src)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen PRIVATE rbd_runtime)
  add_library(${RC_NAMESPACE}::dynamics ALIAS ${target})
endfunction()
