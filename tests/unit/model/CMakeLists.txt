# model/: the URDF description (loading, errors), the leg kinematics (finite differences,
# inverse round trips) and the planner-side LegGeometry against the URDF. MuJoCo-based
# cross-checks of the same model live in tests/sim/biped_test.cpp.
add_executable(model_test description_test.cpp kinematics_test.cpp assets_test.cpp)
target_link_libraries(model_test PRIVATE stoft::model GTest::gtest_main)
stoft_target_defaults(model_test)
gtest_discover_tests(model_test)
