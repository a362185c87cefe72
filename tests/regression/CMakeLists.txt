# Regression against committed golden data: datasets/kicks-200-reference.json (the
# hard-constrained optimum of every kick, `stoft dataset reference`) against the dataset it was
# solved for, and the in-tree L-BFGS plans of a fixed subset against it.
add_executable(stoft_regression_tests reference_test.cpp)
target_link_libraries(stoft_regression_tests PRIVATE stoft::reports GTest::gtest_main)
target_compile_definitions(stoft_regression_tests PRIVATE
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stoft_target_defaults(stoft_regression_tests)
gtest_discover_tests(stoft_regression_tests DISCOVERY_TIMEOUT 60)
