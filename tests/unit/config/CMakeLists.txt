# config/: the schema tables, the loader (round trips, refusals by dotted key, precedence) and
# grid expansion and seeds, the list-of-numbers and nullable kinds, against the structs' own defaults and sim/'s angle-only sweep.
add_executable(config_tests config_test.cpp grid_test.cpp perception_config_test.cpp numbers_test.cpp)
target_link_libraries(config_tests PRIVATE stoft::config GTest::gtest_main)
stoft_target_defaults(config_tests)
gtest_discover_tests(config_tests DISCOVERY_TIMEOUT 60)
