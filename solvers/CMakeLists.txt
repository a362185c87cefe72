stoft_layer(solvers
  SOURCES
    src/options.cpp
    src/problem.cpp
    src/registry.cpp
    src/lbfgs.cpp
    src/nlopt_backend.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt)
