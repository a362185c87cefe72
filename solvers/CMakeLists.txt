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
    src/qp_range_space.cpp
    src/qp_constraints.cpp
    src/dense_kernels.cpp
    src/qp_ipopt.cpp
    src/gradient_checker.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt PkgConfig::IPOPT Ceres::ceres)
# The QP's dense kernels are built for the baseline target and for AVX2 + FMA in one file
# (see src/dense_kernels.h); omp simd marks their loops, reductions included.
set_source_files_properties(src/dense_kernels.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-O3")
