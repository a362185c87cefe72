#include "stoft/control/mpc_scenarios.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace stoft::control {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight = 0.9;       // m, CoM reference height
constexpr double kHalfWidth = 0.1;    // m, feet either side of the CoM
// The walking scenarios' gait: each leg 0.3 s stance, 0.2 s swing, legs half a period apart,
// so two 0.05 s double supports per 0.5 s cycle.
constexpr double kPeriod = 0.5;
constexpr double kStance = 0.3;

// Uniform in [lo, hi) from the generator's raw bits (the <random> distributions are
// implementation-defined, the engine is not).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double operator()(double lo, double hi) {
    const double unit = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * unit;
  }

 private:
  std::mt19937_64 rng_;
};

Eigen::Matrix3d rot_z(double psi) {
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

bool in_stance(int leg, double t) {
  double phase = std::fmod(t + leg * 0.5 * kPeriod, kPeriod);
  if (phase < 0.0) phase += kPeriod;
  return phase < kStance;
}

// Perturbed state around a reference: small roll/pitch, position, velocity and rate errors.
SrbState perturbed(Draw& draw, const SrbReference& ref, double velocity_error) {
  SrbState s;
  s.orientation = {draw(-0.05, 0.05), draw(-0.05, 0.05), ref.yaw + draw(-0.05, 0.05)};
  s.position = ref.position + Eigen::Vector3d(draw(-0.02, 0.02), draw(-0.02, 0.02),
                                              draw(-0.02, 0.02));
  s.velocity = ref.velocity + Eigen::Vector3d(draw(-0.1, 0.1), draw(-0.1, 0.1), draw(-0.05, 0.05));
  const double push = draw(0.0, velocity_error);
  const double direction = draw(-kPi, kPi);
  s.velocity += push * Eigen::Vector3d(std::cos(direction), std::sin(direction), 0.0);
  s.angular_velocity = Eigen::Vector3d(draw(-0.2, 0.2), draw(-0.2, 0.2), ref.yaw_rate + draw(-0.1, 0.1));
  return s;
}

// Contact schedule and footholds of the walking gait from clock t0: a foot in stance at knot 0
// stays where it is (near its nominal place); a foot that lands during the horizon lands on the
// Raibert foothold p_hip + v T_stance / 2 at its landing time, oriented with the heading.
void walking_knots(Draw& draw, const SrbMpcOptions& options, const SrbState& state,
                   const SrbReference& ref, double t0, MpcCase& c) {
  const double dt = options.dt;
  for (int i = 0; i < kMpcFeet; ++i) {
    const double side = i == 0 ? 1.0 : -1.0;
    Eigen::Vector3d position = state.position +
                               rot_z(ref.yaw) * Eigen::Vector3d(draw(-0.1, 0.1), side * kHalfWidth, 0.0);
    position.z() = 0.0;
    Eigen::Matrix3d rotation = rot_z(ref.yaw + draw(-0.1, 0.1));
    bool was_stance = false;
    for (int k = 0; k < options.horizon; ++k) {
      const double t = t0 + k * dt;
      const bool stance = in_stance(i, t);
      if (stance && !was_stance && k > 0) {
        const double yaw = ref.yaw + ref.yaw_rate * k * dt;
        const Eigen::Vector3d velocity = rot_z(ref.yaw_rate * k * dt) * ref.velocity;
        Eigen::Vector3d hip = ref.position + velocity * (k * dt) +
                              rot_z(yaw) * Eigen::Vector3d(0.0, side * kHalfWidth, 0.0);
        position = hip + 0.5 * kStance * velocity;
        position.z() = 0.0;
        rotation = rot_z(yaw);
      }
      MpcFoot& foot = c.knots[static_cast<std::size_t>(k)].foot[static_cast<std::size_t>(i)];
      foot.stance = stance;
      foot.position = position;
      foot.rotation = rotation;
      was_stance = stance;
    }
  }
}

MpcCase make_case(MpcScenario scenario, int index, Draw& draw, const SrbMpcOptions& options) {
  MpcCase c;
  c.name = std::string(to_string(scenario)) + "-" + std::to_string(index);
  c.knots.resize(static_cast<std::size_t>(options.horizon));
  SrbReference& ref = c.reference;
  ref.yaw = draw(-kPi, kPi);
  ref.position = Eigen::Vector3d(draw(-1.0, 1.0), draw(-1.0, 1.0), kHeight);
  switch (scenario) {
    case MpcScenario::stand:
    case MpcScenario::single_left:
    case MpcScenario::single_right: {
      c.state = perturbed(draw, ref, 0.0);
      for (int i = 0; i < kMpcFeet; ++i) {
        const double side = i == 0 ? 1.0 : -1.0;
        bool stance = true;
        Eigen::Vector3d offset(draw(-0.02, 0.02), side * kHalfWidth, 0.0);
        if (scenario != MpcScenario::stand) {
          const int stance_leg = scenario == MpcScenario::single_left ? 0 : 1;
          stance = i == stance_leg;
          // Balancing on one foot: the CoM is above it.
          offset.y() = stance ? draw(-0.02, 0.02) : side * 2.0 * kHalfWidth;
        }
        Eigen::Vector3d position = ref.position + rot_z(ref.yaw) * offset;
        position.z() = 0.0;
        const Eigen::Matrix3d rotation = rot_z(ref.yaw + draw(-0.1, 0.1));
        for (MpcKnot& knot : c.knots) {
          knot.foot[static_cast<std::size_t>(i)] = MpcFoot{stance, position, rotation};
        }
      }
      break;
    }
    case MpcScenario::walk:
    case MpcScenario::walk_turn:
    case MpcScenario::push: {
      double vx = 0.0;
      double vy = 0.0;
      if (scenario == MpcScenario::walk) {
        vx = draw(-0.3, 1.0);
        vy = draw(-0.2, 0.2);
      } else if (scenario == MpcScenario::walk_turn) {
        vx = draw(0.0, 0.5);
        ref.yaw_rate = draw(-0.6, 0.6);
      }
      ref.velocity = rot_z(ref.yaw) * Eigen::Vector3d(vx, vy, 0.0);
      c.state = perturbed(draw, ref, scenario == MpcScenario::push ? 0.5 : 0.0);
      walking_knots(draw, options, c.state, ref, draw(0.0, kPeriod), c);
      break;
    }
  }
  return c;
}

}  // namespace

std::string_view to_string(MpcScenario scenario) {
  switch (scenario) {
    case MpcScenario::stand:
      return "stand";
    case MpcScenario::single_left:
      return "single-left";
    case MpcScenario::single_right:
      return "single-right";
    case MpcScenario::walk:
      return "walk";
    case MpcScenario::walk_turn:
      return "walk-turn";
    case MpcScenario::push:
      return "push";
  }
  return "unknown";
}

const std::vector<MpcScenario>& all_mpc_scenarios() {
  static const std::vector<MpcScenario> all{MpcScenario::stand,       MpcScenario::single_left,
                                            MpcScenario::single_right, MpcScenario::walk,
                                            MpcScenario::walk_turn,   MpcScenario::push};
  return all;
}

std::vector<MpcCase> make_mpc_cases(const SrbMpcOptions& options, int per_scenario,
                                    std::uint64_t seed) {
  Draw draw(seed);
  std::vector<MpcCase> cases;
  for (MpcScenario scenario : all_mpc_scenarios()) {
    for (int i = 0; i < per_scenario; ++i) cases.push_back(make_case(scenario, i, draw, options));
  }
  return cases;
}

std::vector<RecordedQp> record_mpc_qps(const SrbMpcOptions& options,
                                       std::span<const MpcCase> cases) {
  SrbMpc mpc(options);
  std::vector<RecordedQp> recorded;
  recorded.reserve(cases.size());
  for (const MpcCase& c : cases) {
    mpc.update(c.state, c.reference, c.knots);
    const solvers::QpProblem qp = mpc.last_qp();
    if (qp.variables() == 0) continue;  // refused before a QP existed
    RecordedQp r;
    r.name = c.name;
    r.qp = solvers::QpData::copy_of(qp);
    recorded.push_back(std::move(r));
  }
  return recorded;
}

}  // namespace stoft::control
