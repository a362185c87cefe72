include(GoogleTest)
add_subdirectory(unit/solvers)
add_subdirectory(unit/planners)
add_subdirectory(sim)
add_subdirectory(cli)
# add_subdirectory(regression)  # needs datasets/kicks-200-reference.json
