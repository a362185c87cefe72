<?xml version="1.0"?>
<!--
  PEARL-like biped (stoft): 1.50 m tall, 40 kg, 5 DoF per leg (hip yaw, hip roll, hip pitch,
  knee, ankle pitch) and line feet with no ankle roll. This file is the single source of truth:
  model/ reads it with urdfdom (kinematics, inertias, limits) and sim/ generates the MuJoCo
  scene from that same description.

  Frames: x forward, y left, z up. The base link "trunk" has its origin at the pelvis centre,
  midway between the two hip joint centres; the hips are 0.20 m apart and all three hip axes
  meet at the hip joint centre. Joint axes follow model/include/stoft/model/leg.h: yaw about
  z, roll about x, pitch about y (right-hand rule), and all-zero joints hang the legs straight
  down. A positive hip pitch swings the foot backwards, a positive knee angle flexes the shank
  backwards, a positive hip roll moves the foot to the robot's left.

  Masses: 35 kg in the trunk (arms, head, electronics and the battery lumped in), 2.5 kg per
  leg, most of it at the hip (motors sit high and drive the knee and ankle through linkages,
  as on PEARL), so the single-rigid-body model the MPC uses holds. Inertias are those of solid
  boxes and cylinders of the link's mass and rough size.

  Limits: efforts follow the class of quasi-direct-drive actuators a 40 kg biped carries
  (hip 60-80 N m, knee 120 N m through a 1:1.x linkage, ankle 40 N m); velocities are their
  no-load speeds. Ranges keep the two legs apart (inward roll and yaw smaller than outward)
  and leave the knee a hard stop at straight (0 rad), as a real knee has.

  Collision geometry (URDF has no capsule): a box trunk with a sphere head; cylinders for the
  thigh and shank, kept clear of the joints; each foot is two spheres, toe and heel, whose
  lowest points lie on the sole line 0.04 m below the ankle axis, 0.13 m ahead of and 0.07 m
  behind it. Two point contacts on one line are the line foot: the ground can push and rub
  the foot but cannot make a moment about its long axis. The sole frame "<side>_sole" (on the
  sole, under the ankle axis, axes of the foot) is the foot frame of the kinematics.
-->
<robot name="pearl_like_biped">
  <link name="trunk">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="35.0"/>
      <inertia ixx="1.34867" ixy="0" ixz="0" iyy="1.19117" iyz="0" izz="0.439833"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.35" rpy="0 0 0"/>
      <geometry><box size="0.24 0.34 0.60"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.66" rpy="0 0 0"/>
      <geometry><sphere radius="0.10"/></geometry>
    </collision>
  </link>

  <!-- Head camera at the front of the head sphere, pitched 45 deg down (rpy pitch about y:
       positive tilts x towards -z), so a ball 0.3 m ahead of the feet and a goal 3 m away
       are in one 80 deg (vertical) view. The link's axes are the body convention (x along
       the optical axis, y left, z up in the image); its intrinsics live in
       model/include/stoft/model/camera.h. -->
  <link name="head_camera"/>
  <joint name="head_camera_joint" type="fixed">
    <parent link="trunk"/>
    <child link="head_camera"/>
    <origin xyz="0.09 0 0.66" rpy="0 0.785398163397 0"/>
  </joint>

  <!-- IMU on the pelvis at the base frame's origin, with its axes: its accelerometer then
       reads the base origin's acceleration with no lever-arm terms, which is what the
       controller's estimator assumes. -->
  <link name="imu"/>
  <joint name="imu_joint" type="fixed">
    <parent link="trunk"/>
    <child link="imu"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- ================= left leg ================= -->
  <link name="left_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00021" ixy="0" ixz="0" iyy="0.00021" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="left_hip_yaw" type="revolute">
    <parent link="trunk"/>
    <child link="left_hip_yaw_link"/>
    <origin xyz="0 0.10 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.4" upper="0.8" effort="60" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="left_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000625" ixy="0" ixz="0" iyy="0.000579167" iyz="0" izz="0.000579167"/>
    </inertial>
  </link>
  <joint name="left_hip_roll" type="revolute">
    <parent link="left_hip_yaw_link"/>
    <child link="left_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.6" effort="80" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="left_thigh">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.01119" ixy="0" ixz="0" iyy="0.01119" iyz="0" izz="0.00072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="left_hip_pitch" type="revolute">
    <parent link="left_hip_roll_link"/>
    <child link="left_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.7" effort="80" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="left_shank">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00612917" ixy="0" ixz="0" iyy="0.00612917" iyz="0" izz="0.000225"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="left_knee" type="revolute">
    <parent link="left_thigh"/>
    <child link="left_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="120" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="left_foot">
    <inertial>
      <origin xyz="0.03 0 -0.025" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.00104" iyz="0" izz="0.00116"/>
    </inertial>
    <collision>
      <origin xyz="0.13 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.07 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="left_ankle_pitch" type="revolute">
    <parent link="left_shank"/>
    <child link="left_foot"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="0.8" effort="40" velocity="25"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="left_sole"/>
  <joint name="left_sole_joint" type="fixed">
    <parent link="left_foot"/>
    <child link="left_sole"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>

  <!-- ================= right leg ================= -->
  <link name="right_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00021" ixy="0" ixz="0" iyy="0.00021" iyz="0" izz="0.00024"/>
    </inertial>
  </link>
  <joint name="right_hip_yaw" type="revolute">
    <parent link="trunk"/>
    <child link="right_hip_yaw_link"/>
    <origin xyz="0 -0.10 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.4" effort="60" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="right_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000625" ixy="0" ixz="0" iyy="0.000579167" iyz="0" izz="0.000579167"/>
    </inertial>
  </link>
  <joint name="right_hip_roll" type="revolute">
    <parent link="right_hip_yaw_link"/>
    <child link="right_hip_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.3" effort="80" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="right_thigh">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.01119" ixy="0" ixz="0" iyy="0.01119" iyz="0" izz="0.00072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="right_hip_pitch" type="revolute">
    <parent link="right_hip_roll_link"/>
    <child link="right_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.7" effort="80" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="right_shank">
    <inertial>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00612917" ixy="0" ixz="0" iyy="0.00612917" iyz="0" izz="0.000225"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.19" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="right_knee" type="revolute">
    <parent link="right_thigh"/>
    <child link="right_shank"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.4" effort="120" velocity="20"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="right_foot">
    <inertial>
      <origin xyz="0.03 0 -0.025" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.00104" iyz="0" izz="0.00116"/>
    </inertial>
    <collision>
      <origin xyz="0.13 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.07 0 -0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="right_ankle_pitch" type="revolute">
    <parent link="right_shank"/>
    <child link="right_foot"/>
    <origin xyz="0 0 -0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="0.8" effort="40" velocity="25"/>
    <dynamics damping="0.05" friction="0"/>
  </joint>

  <link name="right_sole"/>
  <joint name="right_sole_joint" type="fixed">
    <parent link="right_foot"/>
    <child link="right_sole"/>
    <origin xyz="0 0 -0.04" rpy="0 0 0"/>
  </joint>
</robot>
