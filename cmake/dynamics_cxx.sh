#!/bin/sh
# The compiler launcher of the generated dynamics (cmake/dynamics_compiler.cmake): CMake's compile command
# for the project's compiler, run by IIWA_DYNAMICS_CXX instead, with the same flags. The project's
# GCC-only warning switches (-Wno-maybe-uninitialized, ...) mean nothing to clang: not an error there.
# usage: dynamics_cxx.sh COMPILER PROJECT_COMPILER ARGS...
set -e
cxx="$1"
shift 2
exec "$cxx" -Wno-unknown-warning-option "$@"
