#pragma once
// Geometry of the PEARL-like biped's legs (5 DoF each: hip yaw, hip roll, hip pitch, knee,
// ankle pitch; line feet) and the forward kinematics the planners need to place the other leg.
//
// Frame: a hip frame has its origin at the hip joint centre and axes aligned with the pelvis
// (x forward, y left, z up). Joint axes: yaw about z, roll about x, pitch about y (right-hand
// rule, so a positive hip pitch swings the foot backwards and a positive knee angle flexes the
// shank backwards). At all-zero joints the leg hangs straight down.
//
// These are the planner-side defaults for a 1.5 m, 40 kg biped (leg length about 0.8 m, hips
// 0.2 m apart). BipedKinematics reads the same dimensions from the robot's URDF
// (BipedKinematics::geometry()); these defaults serve code that has no description loaded.

#include <Eigen/Core>

namespace stoft::model {

struct LegGeometry {
  double hip_width = 0.20;           // distance between the two hip joint centres (m)
  double thigh_length = 0.38;        // hip pitch axis to knee (m)
  double shank_length = 0.38;        // knee to ankle (m)
  double ankle_height = 0.04;        // ankle axis to sole (m)
  double toe_length = 0.13;          // ankle to toe tip along the foot (m)
  double heel_length = 0.07;         // ankle to heel along the foot (m)
  double thigh_radius = 0.06;        // collision capsule radii (m)
  double shank_radius = 0.05;
  double foot_radius = 0.03;
  double nominal_hip_height = 0.74;  // hip joint centre above the ground when standing (m)
};

struct LegJoints {
  double hip_yaw = 0.0;
  double hip_roll = 0.0;
  double hip_pitch = 0.0;
  double knee = 0.0;
  double ankle_pitch = 0.0;
};

// Key points of one leg, expressed in the frame whose origin the hip sits at `hip`.
struct LegPoints {
  Eigen::Vector3d hip;
  Eigen::Vector3d knee;
  Eigen::Vector3d ankle;
  Eigen::Vector3d heel;  // on the sole
  Eigen::Vector3d toe;   // on the sole
};

LegPoints leg_points(const LegGeometry& geometry, const LegJoints& joints,
                     const Eigen::Vector3d& hip);

// Furthest a point at the toe tip gets from the hip joint centre: knee straight, ankle pointed
// (the sole in line with the shank, as in a toe kick).
double foot_reach(const LegGeometry& geometry);

// Symmetric knee bend that puts the hip at `hip_height` above a flat sole, foot flat.
LegJoints standing_joints(const LegGeometry& geometry, double hip_height);

}  // namespace stoft::model
