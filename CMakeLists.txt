cmake_minimum_required(VERSION 3.20)
project(iiwa_mpc LANGUAGES CXX VERSION 0.1.0)

# ---------------------------------------------------------------------------
# Build settings: C++20, warnings are errors, Release by default, named ISA.
# ---------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The deployable binary must run on any CPU of the named ISA level: a
# -march=native binary dies with SIGILL elsewhere. Use IIWA_ISA=native only
# for benchmarks on the machine that runs them.
set(IIWA_ISA "x86-64-v3" CACHE STRING "Target ISA level passed to -march (x86-64-v2, x86-64-v3, x86-64-v4, native)")
add_compile_options(-Wall -Wextra -Werror -march=${IIWA_ISA})
if(IIWA_ISA STREQUAL "native" OR IIWA_ISA STREQUAL "x86-64-v4")
  # GCC 12 reports false -W(maybe-)uninitialized inside Eigen's AVX-512 packet code (avx512fintrin.h,
  # extractf64x4 of a half-initialised register) and false -Warray-bounds on its masked loads of
  # 7-vectors; keep -Werror for everything else.
  add_compile_options(-Wno-maybe-uninitialized -Wno-uninitialized -Wno-array-bounds)
endif()
if(IIWA_ISA STREQUAL "x86-64-v2")
  # Without AVX, GCC notes that passing the dynamics' 256-bit lane vectors changed ABI in GCC 4.6
  # (-Wpsabi): only a concern across binaries built with different flags, never within one static program.
  add_compile_options(-Wno-psabi)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Sanitizer builds of the whole project (make test-asan / test-tsan, make fuzz): each in its own build
# folder. The sanitizer runtimes cannot be linked statically, so the programs link dynamically there.
set(IIWA_SANITIZE "" CACHE STRING "sanitizer build: address (ASan + UBSan), thread (TSan), or empty")
option(IIWA_FUZZ "Build the libFuzzer targets (clang; implies ASan + UBSan)" OFF)
if(IIWA_FUZZ)
  set(IIWA_SANITIZE address)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(IIWA_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
elseif(IIWA_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
elseif(NOT IIWA_SANITIZE STREQUAL "")
  message(FATAL_ERROR "IIWA_SANITIZE must be address, thread or empty (got '${IIWA_SANITIZE}')")
endif()
# GCC's flow analysis sees the sanitizers' instrumentation and reports -Wmaybe-uninitialized
# inside libstdc++ (std::regex's std::function moves, GCC 12): false positives, the normal build
# keeps the warning as an error.
if(NOT IIWA_SANITIZE STREQUAL "" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-maybe-uninitialized)
endif()
set(IIWA_STATIC_APPS ON)
if(NOT IIWA_SANITIZE STREQUAL "")
  set(IIWA_STATIC_APPS OFF)
endif()

# /usr/bin/python3 owns Debian's python3-* packages (matplotlib, protobuf); both passed on to the ISA
# paths' sub-build, so set before it.
set(IIWA_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with Debian's python3-* packages")
set(IIWA_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "The read-only shared/ folder (reference data)")

# The compiler of the generated dynamics (clang++ where the project's is GCC), also passed to the sub-build.
include(cmake/dynamics_compiler.cmake)
# The programs' ISA paths (avx512 and avx2 in one binary, chosen at start-up): cmake/isa_paths.cmake.
include(cmake/isa_paths.cmake)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

enable_testing()

# A path sub-build builds its programs' cores and what they link, nothing else (iiwa_isa_program() puts the
# programs back into `all`).
set(IIWA_SUBDIR_SCOPE "")
if(NOT IIWA_ISA_CORE STREQUAL "")
  set(IIWA_SUBDIR_SCOPE EXCLUDE_FROM_ALL)
endif()
add_subdirectory(safety)    # header-only: the damped hold (the one defined fallback torque)
add_subdirectory(codegen ${IIWA_SUBDIR_SCOPE})   # URDF -> fixed-size C++ dynamics (the generator and robot_codegen())
if(TARGET iiwa_isa_avx512)
  add_dependencies(iiwa_isa_avx512 robot-codegen)  # the avx512 path's sub-build runs this generator
endif()
add_subdirectory(robot ${IIWA_SUBDIR_SCOPE})     # the robots' generated dynamics (iiwa14::dynamics, ...)
option(IIWA_BUILD_SOLVER "Build the FDDP solver and what depends on it" ON)
foreach(dir can sim solver task control rt fri loop firmware apps)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt AND (IIWA_BUILD_SOLVER OR NOT dir STREQUAL "solver"))
    add_subdirectory(${dir} ${IIWA_SUBDIR_SCOPE})
  endif()
endforeach()
if(IIWA_ISA_CORE STREQUAL "")
  add_subdirectory(tools)
  add_subdirectory(bench)
  add_subdirectory(tests)
else()  # a path sub-build: only the programs that carry the paths
  add_subdirectory(tools/wcet ${IIWA_SUBDIR_SCOPE})
  add_subdirectory(tools/isa_check ${IIWA_SUBDIR_SCOPE})
  add_subdirectory(bench ${IIWA_SUBDIR_SCOPE})
endif()
