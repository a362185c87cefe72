include(GoogleTest)
add_subdirectory(unit/solvers)
add_subdirectory(unit/planners)
add_subdirectory(cli)
