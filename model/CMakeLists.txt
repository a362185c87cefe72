stoft_layer(model
  SOURCES src/leg.cpp
  DEPS Eigen3::Eigen)
