stoft_layer(planners
  SOURCES
    src/trajectory.cpp
    src/minco.cpp
    src/penalty.cpp
    src/sample_kernels.cpp
    src/swing_problem.cpp
    src/stoft.cpp
    src/bezier.cpp
    src/ball.cpp
    src/kick_log.cpp
    src/calibration.cpp
    src/kick.cpp
  DEPS stoft::model stoft::solvers Eigen3::Eigen
  # Ceres fits the ball model offline (calibration.h); no public header includes it.
  PRIVATE_DEPS Ceres::ceres)
# The sample screens are `omp simd` loops (no OpenMP runtime is linked), built for the baseline
# target and for AVX2 in the same file (see sample_kernels.h).
set_source_files_properties(src/sample_kernels.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
