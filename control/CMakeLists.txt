# control/: the one controller fed by the sim or the hardware (estimator, gait FSM, swing
# references and PD, stance J^T u, the SRB MPC). No MuJoCo, no printing, no allocation per tick.
stoft_layer(control
  SOURCES
    src/gait.cpp
    src/so3.cpp
    src/swing.cpp
    src/estimator.cpp
    src/controller.cpp
    src/kick_control.cpp
    src/srb_mpc.cpp
    src/mpc_scenarios.cpp
    src/srb_mpc_planner.cpp
    src/biped_controller.cpp
  DEPS stoft::model stoft::planners stoft::solvers Eigen3::Eigen)
