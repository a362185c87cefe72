stoft_layer(solvers
  SOURCES
    src/options.cpp
    src/problem.cpp
    src/registry.cpp
    src/backends.cpp
    src/lbfgs.cpp
    src/nlopt_driver.cpp
    src/nlopt_backend.cpp
    src/ipopt_backend.cpp
    src/ceres_backend.cpp
    src/qp.cpp
    src/qp_inhouse.cpp
    src/qp_ipopt.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt PkgConfig::IPOPT Ceres::ceres)
