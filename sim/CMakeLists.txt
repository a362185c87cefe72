# sim/: the MuJoCo 2.2 floating-foot kick lab (scene, episodes, scoring, headless rendering)
# and the sweep runner. No command-line parsing here (cli/ does it) and no printing.
find_package(Threads REQUIRED)
stoft_layer(sim
  SOURCES
    src/mujoco.cpp
    src/biped.cpp
    src/random.cpp
    src/scene.cpp
    src/scoring.cpp
    src/foot_kick.cpp
    src/render.cpp
    src/sweep.cpp
    src/kick_log_recorder.cpp
    src/locomotion.cpp
    src/lab_camera.cpp
    src/frame_set.cpp
    src/robot_perception.cpp
    src/robot_kick.cpp
    src/robot_kick_experiments.cpp
    src/hil.cpp
  DEPS stoft::runtime stoft::control stoft::perception stoft::planners stoft::model mujoco::mujoco Eigen3::Eigen
  PRIVATE_DEPS OpenGL::EGL Threads::Threads)
