# A project outside the tree that uses an installed stoft through its CMake package.
cmake_minimum_required(VERSION 3.25)
project(stoft_consumer LANGUAGES CXX)
find_package(stoft 0.1 REQUIRED)
add_executable(plan_a_kick plan_a_kick.cpp)
# Every exported layer, so that all their dependencies must resolve at link time.
target_link_libraries(plan_a_kick PRIVATE stoft::planners stoft::model stoft::solvers stoft::control
  stoft::runtime stoft::perception stoft::sim)
# The package's asset root, for the test to hand to the program.
file(WRITE ${CMAKE_BINARY_DIR}/asset_dir.txt "${stoft_ASSET_DIR}")
