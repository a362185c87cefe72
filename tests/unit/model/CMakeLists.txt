# model/: the URDF description (loading, errors), the leg kinematics (finite differences,
# inverse round trips) and the planner-side LegGeometry against the URDF. MuJoCo-based
# cross-checks of the same model live in tests/sim/biped_test.cpp.
add_executable(model_test description_test.cpp kinematics_test.cpp assets_test.cpp)
# stoft::solvers for its gradient checker (the Jacobians against finite differences).
target_link_libraries(model_test PRIVATE stoft::model stoft::solvers GTest::gtest_main)
stoft_target_defaults(model_test)
gtest_discover_tests(model_test)
