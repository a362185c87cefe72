# cli/: the `stoft` executable and `stoft-runtime`: they parse flags and call the libraries
# (the reports, problem I/O and bench loop are stoft::reports, reports/).

add_executable(stoft main.cpp)
# `stoft calibrate` (the ball model's Ceres fit), kept in its own file.
target_sources(stoft PRIVATE calibrate_command.cpp command_support.cpp)
# `stoft compare` and `stoft dataset reference`: flags and dispatch.
target_sources(stoft PRIVATE compare_command.cpp)
# `stoft sim`, `stoft sweep`, `stoft merge`: the MuJoCo kick lab and the accuracy study.
target_sources(stoft PRIVATE sim_command.cpp hil_command.cpp sweep_command.cpp robot_kick_command.cpp)
# `stoft config` and --config/--set (config/: the tree; the grid sweep's files: reports/).
target_sources(stoft PRIVATE config_command.cpp)
# `stoft plan --grid/--set` over a problem's keys.
target_sources(stoft PRIVATE plan_grid.cpp)
# `stoft report kicks` and `stoft report paper`: their flags.
target_sources(stoft PRIVATE kick_report_command.cpp)
# `stoft dataset lab-kick-logs`: kick logs recorded in the lab (datasets/kick-logs-lab.csv).
target_sources(stoft PRIVATE lab_kick_logs_command.cpp)
# `stoft bench mpc`: its phases and the closed-loop QP sequences recorded in the simulator.
target_sources(stoft PRIVATE mpc_phases.cpp)
target_link_libraries(stoft PRIVATE stoft::reports stoft::sim stoft::config CLI11::CLI11 glog::glog)
stoft_target_defaults(stoft)

# `stoft-runtime`: the deployable runtime (runtime/), its own binary so the robot needs no sim/.
add_executable(stoft-runtime runtime_main.cpp)
target_link_libraries(stoft-runtime PRIVATE stoft::runtime CLI11::CLI11 nlohmann_json::nlohmann_json)
stoft_target_defaults(stoft-runtime)
target_sources(stoft PRIVATE runtime_report_command.cpp)
