# model/: the robot description (URDF through urdfdom), leg kinematics and the planner-side leg
# geometry. No MuJoCo here; sim/ builds its scene from this layer's description.
stoft_layer(model
  SOURCES
    src/leg.cpp
    src/description.cpp
    src/biped.cpp
    src/camera.cpp
    src/leg_dynamics.cpp
    src/assets.cpp
  DEPS Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model)
