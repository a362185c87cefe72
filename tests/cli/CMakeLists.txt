# The `stoft` command line, exercised as a user runs it (the built binary, through
# posix_spawn) plus the problem I/O library and plan's problem reader (cli/plan_grid.cpp) directly.
add_executable(stoft_cli_tests
  run_stoft.cpp
  plan_command_test.cpp
  bad_input_test.cpp
  problem_io_test.cpp
  dataset_test.cpp
  bench_command_test.cpp
  compare_command_test.cpp
  hostile_input_test.cpp
  kick_report_test.cpp
  plan_grid_test.cpp
  command_config_test.cpp
  config_record_test.cpp
  plan_problem_table_test.cpp
  ${PROJECT_SOURCE_DIR}/cli/plan_grid.cpp)
target_link_libraries(stoft_cli_tests PRIVATE stoft::reports stoft::config GTest::gtest_main)
target_compile_definitions(stoft_cli_tests PRIVATE
  STOFT_EXE="$<TARGET_FILE:stoft>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(stoft_cli_tests stoft)
stoft_target_defaults(stoft_cli_tests)
gtest_discover_tests(stoft_cli_tests DISCOVERY_TIMEOUT 60)

# `stoft-runtime`'s command line (the same spawning helper, pointed at that binary).
add_executable(stoft_runtime_cli_tests run_stoft.cpp runtime_cli_test.cpp)
target_link_libraries(stoft_runtime_cli_tests PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(stoft_runtime_cli_tests PRIVATE
  STOFT_EXE="$<TARGET_FILE:stoft-runtime>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(stoft_runtime_cli_tests stoft-runtime)
stoft_target_defaults(stoft_runtime_cli_tests)
gtest_discover_tests(stoft_runtime_cli_tests DISCOVERY_TIMEOUT 60)

# The deployable runtime links no MuJoCo, EGL or OpenCV (DESIGN.md: runtime/ without sim/): its
# configuration tree comes from stoft::schema, below sim/.
add_test(NAME RuntimeCli.LinksNoSimulatorLibraries
  COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -iE 'mujoco|libEGL|opencv'" sh $<TARGET_FILE:stoft-runtime>)
