# Programs that carry two ISA paths, chosen at start-up (apps/shell/src/isa_dispatch.cpp):
#   avx512  the whole program compiled -march=x86-64-v4 (8-lane AVX-512 dynamics and solver kernels)
#   avx2    the whole program compiled -march=x86-64-v3 (4-lane AVX2/FMA)
# A CPU without the avx2 path's features is refused at start-up, naming the first missing one.
#
# The main build (IIWA_ISA=x86-64-v3) is the avx2 path: the tests link its libraries. The avx512 path is a
# sub-build of the same sources (<build>/isa-avx512, IIWA_ISA_CORE=avx512, IIWA_ISA=x86-64-v4) that builds
# each path program as its *core*, one relocatable object (cmake/isa_link.py says how); the main build
# links the program from both cores, the dispatcher and what stays outside (the C/C++ runtimes, shared
# libraries, the allocator wrap). The sub-build runs the main build's generator (the build machine need
# not have AVX-512).
#
# IIWA_ISA_PATHS is on for the deployable build (IIWA_ISA=x86-64-v3, no sanitizer); a native, v2, v4 or
# sanitizer build makes ordinary programs of one path.
set(IIWA_ISA_CORE "" CACHE STRING "internal: this build is the sub-build of the named ISA path (cores only)")
set(IIWA_CODEGEN_COMMAND "" CACHE FILEPATH "internal: the generator a path sub-build runs")
option(IIWA_ISA_PATHS "Programs carry the avx512 and avx2 paths (needs IIWA_ISA=x86-64-v3)" ON)
set(IIWA_ISA_PATHS_ACTIVE OFF)
if(IIWA_ISA_PATHS AND IIWA_ISA STREQUAL "x86-64-v3" AND IIWA_SANITIZE STREQUAL "" AND NOT IIWA_FUZZ
   AND IIWA_ISA_CORE STREQUAL "")
  set(IIWA_ISA_PATHS_ACTIVE ON)
endif()
if(NOT IIWA_ISA_CORE STREQUAL "" AND NOT IIWA_ISA_CORE STREQUAL "avx512")
  message(FATAL_ERROR "IIWA_ISA_CORE must be avx512 or empty (got '${IIWA_ISA_CORE}')")
endif()

set(IIWA_ISA_LINK "${IIWA_PYTHON} ${CMAKE_SOURCE_DIR}/cmake/isa_link.py")  # strings: RULE_LAUNCH_LINK is one
# Archives that stay outside every core: the dispatcher (it is `main`, with its rule) and the allocator wrap (one
# __wrap_malloc for the process, the heap counter the loop reads).
set(IIWA_ISA_OUTSIDE "--outside libiiwa_isa_dispatch.a --outside libiiwa_isa_choice.a --outside libiiwa_heap_count.a")
set(IIWA_AVX512_BUILD ${CMAKE_BINARY_DIR}/isa-avx512)

if(IIWA_ISA_PATHS_ACTIVE)
  include(ExternalProject)
  set(iiwa_dynamics_cxx_arg project)  # the main build's choice of compiler for the generated dynamics
  if(IIWA_DYNAMICS_LAUNCHER)
    set(iiwa_dynamics_cxx_arg ${IIWA_DYNAMICS_CXX_USED})
  endif()
  ExternalProject_Add(iiwa_isa_avx512
    SOURCE_DIR ${CMAKE_SOURCE_DIR}
    BINARY_DIR ${IIWA_AVX512_BUILD}
    CMAKE_ARGS -DIIWA_ISA=x86-64-v4 -DIIWA_ISA_CORE=avx512 -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
               -DIIWA_PYTHON=${IIWA_PYTHON} -DIIWA_SHARED_DIR=${IIWA_SHARED_DIR}
               -DIIWA_DYNAMICS_CXX=${iiwa_dynamics_cxx_arg}
               -DIIWA_CODEGEN_COMMAND=${CMAKE_BINARY_DIR}/bin/robot-codegen
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON)  # after robot-codegen: CMakeLists.txt adds the dependency
  message(STATUS "ISA paths: programs carry avx512 (sub-build ${IIWA_AVX512_BUILD}) and avx2 (this build)")
endif()

# iiwa_isa_program(<target>): <target> carries the paths (in the main build) or is the avx512 path's
# core (in the sub-build). Elsewhere an ordinary program.
function(iiwa_isa_program target)
  if(NOT IIWA_ISA_CORE STREQUAL "" OR IIWA_ISA_PATHS_ACTIVE)
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${CMAKE_SOURCE_DIR}/cmake/isa_link.py)
  endif()
  if(NOT IIWA_ISA_CORE STREQUAL "")
    set_property(TARGET ${target} PROPERTY EXCLUDE_FROM_ALL FALSE)  # its directory is not in `all`
    set_property(TARGET ${target} PROPERTY RULE_LAUNCH_LINK
      "${IIWA_ISA_LINK} core --path ${IIWA_ISA_CORE} ${IIWA_ISA_OUTSIDE} --")
  elseif(IIWA_ISA_PATHS_ACTIVE)
    get_target_property(dir ${target} RUNTIME_OUTPUT_DIRECTORY)
    set(core ${IIWA_AVX512_BUILD}/bin/${target})
    target_link_libraries(${target} PRIVATE iiwa_isa_dispatch)
    set_property(TARGET ${target} PROPERTY RULE_LAUNCH_LINK
      "${IIWA_ISA_LINK} program --path avx2 --core avx512=${core} --work ${CMAKE_BINARY_DIR}/isa-cores ${IIWA_ISA_OUTSIDE} --")
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${core})
    add_dependencies(${target} iiwa_isa_avx512)
  endif()
endfunction()
