# `stoft report paper --quick`: the whole reduced paper report, run once as a user runs it (the
# built binary), then its report.md, results.json and every figure parsed and checked. One ctest
# case (the run takes a few minutes), labelled `paper` so that `ctest -LE paper` can skip it.
add_executable(stoft_paper_report_test ../cli/run_stoft.cpp paper_report_test.cpp)
target_include_directories(stoft_paper_report_test PRIVATE ../cli)
target_link_libraries(stoft_paper_report_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(stoft_paper_report_test PRIVATE
  STOFT_EXE="$<TARGET_FILE:stoft>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(stoft_paper_report_test stoft)
stoft_target_defaults(stoft_paper_report_test)
add_test(NAME paper_report_quick COMMAND stoft_paper_report_test)
stoft_test_timeout(timeout 900)
set_tests_properties(paper_report_quick PROPERTIES TIMEOUT ${timeout} LABELS paper)

# The runtime report's text against its committed runs (reports/runtime/): fast, no run made.
# (run_stoft.cpp for its read_file; no run of the binary.)
add_executable(stoft_runtime_report_test ../cli/run_stoft.cpp runtime_report_test.cpp)
target_include_directories(stoft_runtime_report_test PRIVATE ../cli)
target_link_libraries(stoft_runtime_report_test PRIVATE stoft::reports GTest::gtest_main)
target_compile_definitions(stoft_runtime_report_test PRIVATE
  STOFT_EXE="$<TARGET_FILE:stoft>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stoft_target_defaults(stoft_runtime_report_test)
gtest_discover_tests(stoft_runtime_report_test DISCOVERY_TIMEOUT 60)
