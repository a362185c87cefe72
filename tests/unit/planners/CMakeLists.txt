add_executable(planners_test minco_test.cpp swing_problem_test.cpp stoft_test.cpp)
target_link_libraries(planners_test PRIVATE stoft::planners GTest::gtest_main)
stoft_target_defaults(planners_test)
gtest_discover_tests(planners_test)
