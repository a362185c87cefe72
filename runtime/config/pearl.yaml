# The PEARL-like biped's runtime configuration (runtime/config.h documents every field; every
# key is required, an unknown one is refused). Motor units are the actuator's output (after its
# own gearbox); joint = direction * (motor - zero_offset) / gear_ratio. The knees go through a
# 2:1 linkage; the right leg's knee motor is mounted mirrored (direction -1).
robot:
  urdf: ../../model/assets/pearl.urdf   # relative to this file
  stand_hip_height: 0.74                # m, the stand pose the start-up moves to
loop:
  rate_hz: 1000
  realtime_priority: 80                 # SCHED_FIFO, when permitted
can:
  buses: [can0, can1]                   # left leg on can0, right leg on can1
  master_id: 0                          # CAN id of the motors' replies
udp:                                    # --transport udp: bus i on runtime_port+i <-> robot_port+i
  host: 127.0.0.1
  runtime_port: 47310
  robot_port: 47320
imu:
  source: udp                           # runtime/imu.h datagrams
  port: 47330
operator:
  port: 47340                           # UDP JSON commands on the loopback
  max_acceleration: 0.5                 # m/s^2, the walking command's ramp
  max_yaw_acceleration: 1.0             # rad/s^2
startup:
  enable_timeout_s: 1.0
  stand_time_s: 1.0
  blend_time_s: 0.3
safety:
  watchdog_ms: 5
  damping_kd: 1.0                       # joint N m s/rad
  max_tilt_deg: 45
joints:
  left_hip_yaw:
    bus: can0
    motor_id: 1
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-72, 72], kp: [0, 500], kd: [0, 5]}
    torque_limit: 60
    soft_limits: [-0.38, 0.78]
    velocity_limit: 20
    kp: 100
    kd: 4
  left_hip_roll:
    bus: can0
    motor_id: 2
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-96, 96], kp: [0, 500], kd: [0, 5]}
    torque_limit: 80
    soft_limits: [-0.28, 0.58]
    velocity_limit: 20
    kp: 100
    kd: 4
  left_hip_pitch:
    bus: can0
    motor_id: 3
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-96, 96], kp: [0, 500], kd: [0, 5]}
    torque_limit: 80
    soft_limits: [-1.78, 0.68]
    velocity_limit: 20
    kp: 300
    kd: 4
  left_knee:
    bus: can0
    motor_id: 4
    direction: 1
    zero_offset: 0.3
    gear_ratio: 2.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-72, 72], kp: [0, 500], kd: [0, 5]}
    torque_limit: 60
    soft_limits: [0.02, 2.38]
    velocity_limit: 20
    kp: 300
    kd: 4
  left_ankle_pitch:
    bus: can0
    motor_id: 5
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-48, 48], kp: [0, 500], kd: [0, 5]}
    torque_limit: 40
    soft_limits: [-0.98, 0.78]
    velocity_limit: 25
    kp: 300
    kd: 4
  right_hip_yaw:
    bus: can1
    motor_id: 1
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-72, 72], kp: [0, 500], kd: [0, 5]}
    torque_limit: 60
    soft_limits: [-0.78, 0.38]
    velocity_limit: 20
    kp: 100
    kd: 4
  right_hip_roll:
    bus: can1
    motor_id: 2
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-96, 96], kp: [0, 500], kd: [0, 5]}
    torque_limit: 80
    soft_limits: [-0.58, 0.28]
    velocity_limit: 20
    kp: 100
    kd: 4
  right_hip_pitch:
    bus: can1
    motor_id: 3
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-96, 96], kp: [0, 500], kd: [0, 5]}
    torque_limit: 80
    soft_limits: [-1.78, 0.68]
    velocity_limit: 20
    kp: 300
    kd: 4
  right_knee:
    bus: can1
    motor_id: 4
    direction: -1
    zero_offset: 0.3
    gear_ratio: 2.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-72, 72], kp: [0, 500], kd: [0, 5]}
    torque_limit: 60
    soft_limits: [0.02, 2.38]
    velocity_limit: 20
    kp: 300
    kd: 4
  right_ankle_pitch:
    bus: can1
    motor_id: 5
    direction: 1
    zero_offset: 0.0
    gear_ratio: 1.0
    ranges: {position: [-12.5, 12.5], velocity: [-45, 45], torque: [-48, 48], kp: [0, 500], kd: [0, 5]}
    torque_limit: 40
    soft_limits: [-0.98, 0.78]
    velocity_limit: 25
    kp: 300
    kd: 4
