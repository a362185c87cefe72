# model/: the robot description (URDF through urdfdom), leg kinematics and the planner-side leg
# geometry. No MuJoCo here; sim/ builds its scene from this layer's description.
stoft_layer(model
  SOURCES
    src/leg.cpp
    src/description.cpp
    src/biped.cpp
    src/camera.cpp
    src/leg_dynamics.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model)
# default_urdf_path(): the assets of the source tree, found from any working directory.
target_compile_definitions(stoft_model PRIVATE
  STOFT_MODEL_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")
