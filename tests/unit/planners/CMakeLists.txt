add_executable(planners_test minco_test.cpp swing_problem_test.cpp sample_kernels_test.cpp stoft_test.cpp
  backends_on_stoft_test.cpp
  ball_test.cpp calibration_test.cpp kick_test.cpp dense_check_test.cpp)
target_link_libraries(planners_test PRIVATE stoft::planners GTest::gtest_main)
# sample_kernels_test reaches the internal kernels header.
target_include_directories(planners_test PRIVATE ${PROJECT_SOURCE_DIR}/planners/src)
# calibration_test reads the committed datasets/kick-logs-synthetic.csv (golden check).
target_compile_definitions(planners_test PRIVATE STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stoft_target_defaults(planners_test)
gtest_discover_tests(planners_test)
