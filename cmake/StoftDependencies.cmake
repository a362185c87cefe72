# Finds every third-party library and fails with the Debian package to install.
# `make deps` installs all of them.

function(stoft_require_package name debian_package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    message(FATAL_ERROR
      "stoft: ${name} not found. Install the Debian package '${debian_package}' "
      "(or run `make deps`).")
  endif()
endfunction()

stoft_require_package(Eigen3 libeigen3-dev 3.3 NO_MODULE)
stoft_require_package(NLopt libnlopt-cxx-dev)
stoft_require_package(Ceres libceres-dev)
stoft_require_package(CLI11 libcli11-dev)
stoft_require_package(nlohmann_json nlohmann-json3-dev)
stoft_require_package(yaml-cpp libyaml-cpp-dev)
# The robot description (model/assets/*.urdf) is read with urdfdom.
stoft_require_package(urdfdom liburdfdom-dev)
# MuJoCo's config names /usr/include/libqhull_r/ in its imported target: without libqhull-dev
# find_package(mujoco) fails (NOTES.md).
stoft_require_package(mujoco "libmujoco-dev libqhull-dev")
# Ball and goal detection in perception/ (core, imgproc, imgcodecs of Debian's OpenCV 4).
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  message(FATAL_ERROR "stoft: OpenCV not found. Install the Debian package 'libopencv-dev' "
    "(or run `make deps`).")
endif()
set(STOFT_OPENCV_LIBS opencv_core opencv_imgproc opencv_imgcodecs)
# Headless rendering in sim/ (EGL with no surface, Mesa's llvmpipe on the CPU).
find_package(OpenGL QUIET COMPONENTS EGL)
if(NOT TARGET OpenGL::EGL)
  message(FATAL_ERROR "stoft: EGL not found. Install the Debian packages "
    "'libegl-dev libegl-mesa0 libgl1-mesa-dri' (or run `make deps`).")
endif()

find_package(PkgConfig QUIET)
if(NOT PKG_CONFIG_FOUND)
  message(FATAL_ERROR "stoft: pkg-config not found. Install the Debian package 'pkg-config'.")
endif()
pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
if(NOT IPOPT_FOUND)
  message(FATAL_ERROR "stoft: Ipopt not found by pkg-config. Install 'coinor-libipopt-dev'.")
endif()

if(STOFT_BUILD_TESTS)
  stoft_require_package(GTest libgtest-dev)
endif()
if(STOFT_BUILD_BENCHMARKS)
  stoft_require_package(benchmark libbenchmark-dev)
endif()
