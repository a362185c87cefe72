cmake_minimum_required(VERSION 3.25)
project(stoft VERSION 0.1.0 LANGUAGES CXX)

# Layers (see DESIGN.md): model -> solvers -> planners -> ... -> cli.
# Every layer is one target `stoft_<layer>` with an ALIAS `stoft::<layer>`.

option(STOFT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STOFT_BUILD_BENCHMARKS "Build the Google Benchmark micro benchmarks" ON)
option(STOFT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (make sanitize)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(StoftDependencies)
include(StoftTarget)

add_subdirectory(model)
add_subdirectory(solvers)
add_subdirectory(planners)
add_subdirectory(control)
add_subdirectory(perception)
add_subdirectory(runtime)
add_subdirectory(sim)
add_subdirectory(config)
add_subdirectory(reports)
add_subdirectory(cli)

# `cmake --install`: libraries, headers, binaries, assets and the CMake package; and the build
# tree's own asset root.
include(StoftInstall)

if(STOFT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(STOFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
