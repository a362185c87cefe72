# runtime/: the motor protocol, datagrams, SocketCAN frame handling and its start failure, the
# config loader's refusals and its tree, the safety state machine, loop statistics, operator commands, and a
# bounded decoder fuzz. Every test runs in well under a second.
add_executable(runtime_test
  protocol_test.cpp
  transport_test.cpp
  config_test.cpp
  config_tree_test.cpp
  safety_test.cpp
  operator_test.cpp
  mpc_worker_test.cpp)
target_link_libraries(runtime_test PRIVATE stoft::runtime yaml-cpp GTest::gtest_main)
target_compile_definitions(runtime_test PRIVATE STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stoft_target_defaults(runtime_test)
gtest_discover_tests(runtime_test)
