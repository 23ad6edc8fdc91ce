cmake_minimum_required(VERSION 3.25)
project(chute_flow VERSION 0.1.0 LANGUAGES C CXX)  # C: CMake's HDF5 probe compiles C

# Release with optimisation unless the caller asks for something else.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CHUTE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)
option(CHUTE_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

add_library(chute_warnings INTERFACE)
target_compile_options(chute_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)
if(CHUTE_WARNINGS_AS_ERRORS)
  target_compile_options(chute_warnings INTERFACE -Werror)
endif()
# Bit-for-bit reproducibility: no contraction of a*b+c into FMA, which the
# compiler would otherwise do differently in differently inlined copies.
add_compile_options(-ffp-contract=off)
# sqrt of a negative number is a bug caught elsewhere; errno is never read.
add_compile_options(-fno-math-errno)
if(CHUTE_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP)

add_subdirectory(engine)
add_subdirectory(io)
add_subdirectory(proto)
add_subdirectory(scenefile)
add_subdirectory(eventlog)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(apps)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
