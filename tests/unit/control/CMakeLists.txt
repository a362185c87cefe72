add_executable(control_test gait_test.cpp so3_test.cpp swing_test.cpp estimator_test.cpp
                            external_mpc_test.cpp)
target_link_libraries(control_test PRIVATE stoft::control GTest::gtest_main)
stoft_target_defaults(control_test)
gtest_discover_tests(control_test)

add_executable(srb_mpc_test srb_mpc_test.cpp)
target_link_libraries(srb_mpc_test PRIVATE stoft::control GTest::gtest_main)
stoft_target_defaults(srb_mpc_test)
gtest_discover_tests(srb_mpc_test)

# Its own binary: it replaces the C allocator to count allocations.
add_executable(control_no_allocation_test no_allocation_test.cpp)
target_link_libraries(control_no_allocation_test PRIVATE stoft::control GTest::gtest_main)
stoft_target_defaults(control_no_allocation_test)
gtest_discover_tests(control_no_allocation_test)
