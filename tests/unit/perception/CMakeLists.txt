# perception/: the pinhole camera (projection round trips), the ball detector and
# localization on exactly ray-traced synthetic frames, the goal detector, the filter against
# a rolling ball, and bad input. Frames rendered by MuJoCo are tested in tests/sim/.
add_executable(perception_test camera_test.cpp detector_test.cpp filter_test.cpp goal_detector_test.cpp)
target_link_libraries(perception_test PRIVATE stoft::perception GTest::gtest_main)
stoft_target_defaults(perception_test)
gtest_discover_tests(perception_test)
