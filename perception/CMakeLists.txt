# perception/: the camera model, ball and goal detection (OpenCV, classical: no model
# weights), localization and the ball filter over frames. No MuJoCo here; sim/ renders the
# frames this layer reads.
stoft_layer(perception
  SOURCES
    src/camera.cpp
    src/image.cpp
    src/ball_detector.cpp
    src/goal_detector.cpp
    src/ball_filter.cpp
    src/annotate.cpp
  DEPS stoft::planners stoft::model Eigen3::Eigen
  PRIVATE_DEPS ${STOFT_OPENCV_LIBS})
