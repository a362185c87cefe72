stoft_layer(planners
  SOURCES
    src/trajectory.cpp
    src/minco.cpp
    src/penalty.cpp
    src/swing_problem.cpp
    src/stoft.cpp
  DEPS stoft::model stoft::solvers Eigen3::Eigen)
