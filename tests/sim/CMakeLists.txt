# sim/: the ball in MuJoCo against planners' ball model, the scoring geometry, one episode,
# headless rendering, and the sweep (determinism across --jobs, shard merging) through the
# built `stoft` binary. Every test runs in seconds.
add_executable(sim_tests
  ball_physics_test.cpp
  scoring_test.cpp
  episode_test.cpp
  render_test.cpp
  sweep_test.cpp
  grid_sweep_test.cpp
  lab_kick_logs_test.cpp
  locomotion_test.cpp
  robot_kick_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/cli/run_stoft.cpp)
target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_link_libraries(sim_tests PRIVATE stoft::sim nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(sim_tests PRIVATE STOFT_EXE="$<TARGET_FILE:stoft>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sim_tests stoft)
stoft_target_defaults(sim_tests)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)

# The head camera against MuJoCo's camera and a rendered frame, the detector on the committed
# frames (datasets/frames-small; frames-400's earlier misses), the camera perception's refusals.
add_executable(camera_sim_tests camera_test.cpp robot_camera_test.cpp ball_recall_test.cpp ${PROJECT_SOURCE_DIR}/tests/cli/run_stoft.cpp)
target_include_directories(camera_sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_link_libraries(camera_sim_tests PRIVATE stoft::sim stoft::reports nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(camera_sim_tests PRIVATE STOFT_EXE="$<TARGET_FILE:stoft>"
  STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(camera_sim_tests stoft)
stoft_target_defaults(camera_sim_tests)
gtest_discover_tests(camera_sim_tests DISCOVERY_TIMEOUT 60)

# The biped scene against model/'s description (FK, inertias, Jacobians) and a standing check.
add_executable(biped_sim_tests biped_test.cpp leg_dynamics_test.cpp)
target_link_libraries(biped_sim_tests PRIVATE stoft::sim GTest::gtest_main)
stoft_target_defaults(biped_sim_tests)
gtest_discover_tests(biped_sim_tests DISCOVERY_TIMEOUT 60)

# stoft-runtime's loop against the emulated robot over UDP for a few seconds (its own binary:
# it interposes the allocator to check the runtime's loop allocates nothing). Real-time closed
# loops: RUN_SERIAL, so that ctest -j does not run another test beside them (a loaded machine
# makes the emulator miss steps and the runtime's kick trip a soft limit).
add_executable(hil_tests hil_test.cpp)
target_link_libraries(hil_tests PRIVATE stoft::sim stoft::runtime GTest::gtest_main)
target_compile_definitions(hil_tests PRIVATE STOFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
stoft_target_defaults(hil_tests)
stoft_test_timeout(timeout 60)
gtest_discover_tests(hil_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${timeout} RUN_SERIAL TRUE)
