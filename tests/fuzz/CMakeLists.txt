# Fuzzing the planner and the parsers: the harness (a library), a short ctest run and the long
# runs as a command (`stoft_fuzz planner|parsers --count N`, counts printed as JSON;
# planner_chunks.sh runs the long planner fuzz in seeded chunks and sums them).
add_library(stoft_fuzz_lib STATIC planner_fuzz.cpp parser_fuzz.cpp)
target_include_directories(stoft_fuzz_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stoft_fuzz_lib PUBLIC stoft::reports stoft::planners)
stoft_target_defaults(stoft_fuzz_lib)

add_executable(stoft_fuzz fuzz_main.cpp)
target_link_libraries(stoft_fuzz PRIVATE stoft_fuzz_lib)
stoft_target_defaults(stoft_fuzz)

add_executable(fuzz_test fuzz_test.cpp)
target_link_libraries(fuzz_test PRIVATE stoft_fuzz_lib GTest::gtest_main)
stoft_target_defaults(fuzz_test)
stoft_test_timeout(timeout 120)
gtest_discover_tests(fuzz_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout})
