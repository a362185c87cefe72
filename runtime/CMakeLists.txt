# runtime/: what drives the real robot from the same controller: the MIT motor protocol, CAN
# transports (SocketCAN for the robot, CAN frames over UDP on the loopback for the emulator),
# the configuration (its tree through config/'s stoft::schema, which needs no sim/), the watchdog and damping state machine, the real-time loop and the
# operator commands. No MuJoCo, no sim/ (DESIGN.md); sim/'s emulated motors use this layer.
find_package(Threads REQUIRED)
stoft_layer(runtime
  SOURCES
    src/protocol.cpp
    src/datagram.cpp
    src/udp_transport.cpp
    src/socketcan_transport.cpp
    src/config.cpp
    src/config_tree.cpp
    src/safety.cpp
    src/loop_stats.cpp
    src/operator.cpp
    src/imu.cpp
    src/runtime.cpp
    src/fuzz.cpp
    src/mpc_worker.cpp
  DEPS stoft::schema stoft::control stoft::model Eigen3::Eigen Threads::Threads nlohmann_json::nlohmann_json)
