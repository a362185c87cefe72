// The biped's real-time pieces: the leg kinematics a 1 kHz controller calls (against MuJoCo's
// own kinematics + site Jacobian for the same leg, measured in the same run), and one physics
// step of the biped scene (its inverse is the real-time factor at 1 ms steps). Run with
// --benchmark_repetitions=N --benchmark_report_aggregates_only=true for medians.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "stoft/model/biped.h"
#include "stoft/sim/biped.h"

namespace {

using namespace stoft;

const sim::BipedSim& shared_sim() {
  static const sim::BipedSim s = [] {
    std::string why;
    return *sim::BipedSim::create(sim::BipedSceneSpec{}, &why);
  }();
  return s;
}

model::LegVector stance_leg() {
  const model::LegGeometry g;
  return model::leg_of(model::standing_pose(g, g.nominal_hip_height), model::Side::left);
}

void BM_FootPoseAndJacobian(benchmark::State& state) {
  const model::BipedKinematics& k = shared_sim().kinematics();
  model::LegVector q = stance_leg();
  model::FootPose pose;
  model::FootJacobian j;
  for (auto _ : state) {
    k.foot_pose_and_jacobian(model::Side::left, q, &pose, &j);
    benchmark::DoNotOptimize(j.data());
    q(2) += 1e-9;
  }
}
BENCHMARK(BM_FootPoseAndJacobian);

void BM_InverseKinematics(benchmark::State& state) {
  const model::BipedKinematics& k = shared_sim().kinematics();
  const model::FootTarget target = k.target_of(model::Side::left, stance_leg());
  model::LegVector q;
  for (auto _ : state) {
    benchmark::DoNotOptimize(k.inverse(model::Side::left, target, &q));
    benchmark::DoNotOptimize(q.data());
  }
}
BENCHMARK(BM_InverseKinematics);

// Reference: MuJoCo's forward kinematics of the whole robot plus the sole site's Jacobian.
void BM_MujocoKinematicsAndSiteJacobian(benchmark::State& state) {
  std::string why;
  sim::BipedSim s = *sim::BipedSim::create(sim::BipedSceneSpec{}, &why);
  s.set_standing_pose(0.74);
  const mjModel& m = s.model();
  std::vector<mjtNum> jacp(3 * m.nv), jacr(3 * m.nv);
  for (auto _ : state) {
    mj_kinematics(&m, &s.data());
    mj_comPos(&m, &s.data());
    mj_jacSite(&m, &s.data(), jacp.data(), jacr.data(), s.sole_site(model::Side::left));
    benchmark::DoNotOptimize(jacp.data());
  }
}
BENCHMARK(BM_MujocoKinematicsAndSiteJacobian);

// One 1 ms physics step of the standing robot under a joint PD hold.
void BM_BipedStep(benchmark::State& state) {
  std::string why;
  sim::BipedSim s = *sim::BipedSim::create(sim::BipedSceneSpec{}, &why);
  s.set_standing_pose(0.74);
  const model::JointVector q_ref = s.joint_positions();
  for (auto _ : state) {
    s.set_joint_torques(2000.0 * (q_ref - s.joint_positions()) - 30.0 * s.joint_velocities());
    s.step();
  }
  state.counters["sim_s_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * s.model().opt.timestep, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BipedStep);

}  // namespace

BENCHMARK_MAIN();
