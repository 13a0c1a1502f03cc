# The compiler of the generated dynamics (the robot_codegen() libraries). GCC 12's register allocation of
# their long straight-line lane passes spills far more than clang 14's, and the code runs slower
# (codegen/README.md has the figures). So where the project's compiler is GCC, these libraries are
# compiled by clang++ through a compiler launcher: the flags stay CMake's for the project (ISA, -O3,
# warnings, -Werror), and the rest of the project, the solver included, stays GCC's.
#
# IIWA_DYNAMICS_CXX: a clang++ to use, or "project" for the project's compiler. Empty (the default): clang++
# where found and the project's compiler is GCC, except in a sanitizer or fuzz build, which keeps the
# project's (its runtime instruments every object alike). The ISA paths' sub-build gets the resolved choice.
set(IIWA_DYNAMICS_CXX "" CACHE STRING "Compiler of the generated dynamics: a clang++, 'project', or empty (clang++ where found)")
set(IIWA_DYNAMICS_LAUNCHER "")
set(IIWA_DYNAMICS_CXX_USED "${CMAKE_CXX_COMPILER}")
if(IIWA_DYNAMICS_CXX STREQUAL "" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND IIWA_SANITIZE STREQUAL "" AND NOT IIWA_FUZZ)
  find_program(IIWA_CLANGXX NAMES clang++ clang++-14 DOC "clang++ for the generated dynamics")
  if(IIWA_CLANGXX)
    set(IIWA_DYNAMICS_CXX_USED "${IIWA_CLANGXX}")
  else()
    message(WARNING "clang++ not found: the generated dynamics are compiled by ${CMAKE_CXX_COMPILER}, measurably slower "
                    "(tools/install-deps.sh installs clang; IIWA_DYNAMICS_CXX=project silences this)")
  endif()
elseif(NOT IIWA_DYNAMICS_CXX STREQUAL "" AND NOT IIWA_DYNAMICS_CXX STREQUAL "project")
  find_program(IIWA_DYNAMICS_CXX_PATH NAMES ${IIWA_DYNAMICS_CXX} NO_CACHE)
  if(NOT IIWA_DYNAMICS_CXX_PATH)
    message(FATAL_ERROR "IIWA_DYNAMICS_CXX='${IIWA_DYNAMICS_CXX}' is not a compiler found on PATH (give a clang++, 'project' or nothing)")
  endif()
  set(IIWA_DYNAMICS_CXX_USED "${IIWA_DYNAMICS_CXX_PATH}")
endif()
if(NOT IIWA_DYNAMICS_CXX_USED STREQUAL CMAKE_CXX_COMPILER)
  set(IIWA_DYNAMICS_LAUNCHER ${CMAKE_SOURCE_DIR}/cmake/dynamics_cxx.sh ${IIWA_DYNAMICS_CXX_USED})
endif()
message(STATUS "generated dynamics compiled by ${IIWA_DYNAMICS_CXX_USED}")
