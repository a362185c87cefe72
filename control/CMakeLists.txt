# control/: the one controller fed by the sim or the hardware (estimator, gait FSM, swing
# references and PD, stance J^T u). No MuJoCo, no printing, no allocation per tick.
stoft_layer(control
  SOURCES
    src/gait.cpp
    src/so3.cpp
    src/swing.cpp
    src/estimator.cpp
    src/controller.cpp
  DEPS stoft::model stoft::planners Eigen3::Eigen)
