# cli/: the `stoft` executable. Problem I/O, JSON conversion, the dataset generator and the
# bench loop live in stoft_cli_lib so that tests link them without running the binary.

add_library(stoft_cli_lib STATIC
  atomic_output.cpp
  problem_io.cpp
  kick_dataset.cpp
  bench.cpp)
add_library(stoft::cli ALIAS stoft_cli_lib)
target_include_directories(stoft_cli_lib PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(stoft_cli_lib
  PUBLIC stoft::planners stoft::solvers stoft::control nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
stoft_target_defaults(stoft_cli_lib)
# `stoft compare` and `stoft dataset reference`: the comparison, its report and the SVG writer.
target_sources(stoft_cli_lib PRIVATE solver_comparison.cpp comparison_report.cpp svg_plot.cpp)

add_executable(stoft main.cpp)
# `stoft calibrate` (the ball model's Ceres fit), kept in its own file.
target_sources(stoft PRIVATE calibrate_command.cpp command_support.cpp)
# `stoft compare` and `stoft dataset reference`: flags and dispatch.
target_sources(stoft PRIVATE compare_command.cpp)
# `stoft sim`, `stoft sweep`, `stoft merge`: the MuJoCo kick lab and the accuracy study.
target_sources(stoft PRIVATE sim_command.cpp hil_command.cpp sweep_command.cpp sweep_report.cpp
  cli_number.cpp robot_kick_command.cpp)
# `stoft report kicks`: the paper's kick experiments on the robot, their logs and figures.
target_sources(stoft PRIVATE kick_report_command.cpp)
# `stoft dataset lab-kick-logs`: kick logs recorded in the lab (datasets/kick-logs-lab.csv).
target_sources(stoft PRIVATE lab_kick_logs_command.cpp)
# `stoft frames` (the head camera's frame set and its figures) and `stoft perceive`.
target_sources(stoft PRIVATE frames_command.cpp frame_io.cpp perceive_command.cpp)
# `stoft bench mpc`: its phases and the closed-loop QP sequences recorded in the simulator.
target_sources(stoft PRIVATE mpc_phases.cpp)
target_link_libraries(stoft PRIVATE stoft::cli stoft::sim CLI11::CLI11 glog::glog)
stoft_target_defaults(stoft)

# `stoft-runtime`: the deployable runtime (runtime/), its own binary so the robot needs no sim/.
add_executable(stoft-runtime runtime_main.cpp)
target_link_libraries(stoft-runtime PRIVATE stoft::runtime CLI11::CLI11 nlohmann_json::nlohmann_json)
stoft_target_defaults(stoft-runtime)
target_sources(stoft PRIVATE runtime_report_command.cpp)
