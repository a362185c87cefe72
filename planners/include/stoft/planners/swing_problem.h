#pragma once
// The STOFT formulation as a solvers::SmoothProblem: eq. (obj_func) over the unconstrained time
// variables tau (T = time_from_tau(tau)) and the free waypoints.
//
// Decision vector x = [tau_0 .. tau_{M-1}, a_B / a_max (3, kick only), then per free waypoint
// its position / kWaypointLength (3), velocity (3) and acceleration / a_max (3)]. The swing
// has two segments A -> B -> C; each is split into extra_waypoints + 1 MINCO pieces by free
// waypoints, so M = 2 (extra_waypoints + 1) and B is the interior waypoint after the first
// segment.
//
// A free waypoint pins its whole state, which the solver chooses, rather than only its position
// with the velocity and acceleration left to jerk optimality. Two reasons: every plan with
// fewer pieces is a point of the finer family (split a quintic anywhere and its halves are
// quintics meeting in p, v, a), so refining never loses a plan and finds cheaper optima than
// the position-only family; and in kick mode all the pins then decouple the pieces, so each
// evaluation takes MINCO's closed form instead of the band solve.
//
// In kick mode B pins p_B and v_B (eqs. phi_con, phi_con_v). The spatial freedom those pins
// leave at B is its acceleration: minimum-jerk optimality alone would fix it (jerk continuity),
// which bends the path through the ball so sharply that the centripetal acceleration breaks
// a_max for fast kicks in a leg-sized workspace (the default kick among them).
// Making a_B a decision variable lets the penalties straighten the strike. It is scaled by
// a_max so that every variable is O(1). Walk mode pins only the apex position.
//
// Setup allocates; evaluate() does not.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "stoft/planners/minco.h"
#include "stoft/planners/penalty.h"
#include "stoft/planners/stoft.h"
#include "stoft/solvers/problem.h"

namespace stoft::planners {
namespace detail {
struct SampleArrays;
struct SampleKernels;
}  // namespace detail

// The terms of eq. (obj_func), individually selectable (gradient checks, reports).
enum class CostTerm : std::uint8_t {
  energy,        // int |jerk|^2
  time,          // rho * sum T
  time_bound,    // segment durations <= t_max
  velocity,      // |v| <= v_max
  acceleration,  // |a| <= a_max
  collision,     // foot sphere outside the other leg's capsules
  workspace,     // |p - hip| <= eps_h
  floor,         // z >= floor_height
};
inline constexpr int kCostTermCount = 8;
std::string_view to_string(CostTerm term);

// The lowest point between quadrature samples, as the floor penalty and constraint see it: the
// minimum over the sample's window [lo, hi] (local times, lo <= 0 <= hi) of the local quadratic
// z + vz t + az t^2 / 2. The samples' windows tile each piece (half a step to either side, one
// side at a piece's ends), so a dip that falls between samples is seen by the sample nearest to
// it, to within the jerk's share |j| (h/2)^3 / 6. dlo_dh and dhi_dh are the window ends'
// derivatives with respect to the step h; dz_dh is z's.
struct FloorDip {
  double z = 0.0;      // lowest height
  double t = 0.0;      // its local time: dz/dz = 1, dz/dvz = t, dz/daz = t^2 / 2
  double dz_dh = 0.0;  // through the window's ends
};
FloorDip floor_dip(double z, double vz, double az, double lo, double hi, double dlo_dh,
                   double dhi_dh);

class SwingProblem final : public solvers::SmoothProblem {
 public:
  // `spec` must be valid (SwingSpec::validate). The spec is copied.
  explicit SwingProblem(const SwingSpec& spec, Formulation formulation = Formulation::penalty);

  // The workspace penalty aims this far inside the sphere (m). An exact penalty holds a limit
  // only to within its residual (smoothing, and a weight just above the multiplier), and the
  // refined kicks, which press against the sphere, would otherwise end their first refined
  // round just beyond FeasibilityTolerance::workspace and pay a second round to get under it.
  // The hard-constrained formulation holds the sphere itself.
  static constexpr double kWorkspaceAim = 0.5e-3;

  int dimension() const override { return dimension_; }
  Eigen::VectorXd initial_point() const override;
  // A starting point on the path of a plan of the same spec with fewer free waypoints (its B
  // at the end of piece `impact_piece`); see the definition for where the waypoints go.
  Eigen::VectorXd initial_point_from(const Trajectory& previous, int impact_piece) const;
  // Value and gradient of cost_scale() * J (eq. obj_func); see the constructor for the scale.
  bool evaluate(const double* x, double* value, double* gradient) override;
  double cost_scale() const { return scale_; }
  // Replaces the penalty weights (the continuation rounds of plan_swing); the cost scale,
  // which only the smooth part sets, stays.
  void set_weights(const PenaltyWeights& weights) { spec_.weights = weights; }

  // Constrained formulation: per segment T/t_max - 1; per quadrature sample |v|^2/v_max^2 - 1,
  // |a|^2/a_max^2 - 1, (eps_r - distance)/1 cm per capsule, (|p - hip| - eps_h)/1 cm,
  // (floor - lowest z of the sample's window, see FloorDip)/1 cm, leaving out what the pins
  // hold fixed (A and C entirely, B's position and, in kick mode, its velocity; B keeps its
  // floor row, whose window moves with a_B) and the duplicate sample where two pieces meet
  // (the junction sample's window reaches into the next piece instead). Zero constraints in the
  // penalty formulation.
  int constraint_count() const override;
  bool evaluate_constraints(const double* x, double* c, double* jacobian) override;
  Formulation formulation() const { return formulation_; }

  // Restricts the cost to the given terms (all by default).
  void set_terms(const std::array<bool, kCostTermCount>& enabled) { enabled_ = enabled; }
  // Per-term values of J (unscaled) at the last evaluate() call.
  const std::array<double, kCostTermCount>& term_values() const { return term_values_; }

  int piece_count() const { return pieces_; }
  int impact_piece() const { return impact_piece_; }  // B is the end of this piece
  // Durations and trajectory for a decision vector.
  Eigen::VectorXd durations(const Eigen::VectorXd& x) const;
  Trajectory trajectory(const Eigen::VectorXd& x);

  const SwingSpec& spec() const { return spec_; }

 private:
  void decode(const double* x);
  // Free waypoint f (segment 0's, then segment 1's) is interior waypoint free_column(f) of
  // MINCO; B is column impact_piece_.
  int free_column(int f) const {
    return f < spec_.extra_waypoints ? f : impact_piece_ + 1 + (f - spec_.extra_waypoints);
  }
  static constexpr int kFreeWaypointSize = 9;  // p / kWaypointLength, v, a / a_max
  // A free waypoint's position is measured in this unit (m), so that its position, velocity
  // (m/s) and acceleration (a_max) variables bend the jerk energy alike on the short strike
  // pieces: a quintic's energy has curvature 720/T^5 in an end position and 192/T^3 in an end
  // velocity, equal for a length unit of 0.52 T, 0.1-0.2 m for the 0.2-0.35 s strikes.
  static constexpr double kWaypointLength = 0.15;
  void set_free_waypoint(int f, const TrajectoryPoint& state, Eigen::VectorXd* x) const;
  // Which of a quadrature sample's position, velocity and acceleration the decision variables
  // move (constrained formulation).
  struct SampleFreedom {
    bool position = false, velocity = false, acceleration = false;
    bool any() const { return position || velocity || acceleration; }
  };
  SampleFreedom sample_freedom(int piece, int j) const;
  // Propagates gc_ and gT_explicit_ through MINCO and the variable maps into gradient[0..n).
  bool chain_to_x(double* gradient);
  // Adds the penalty integrals over the samples (and their partials) for the enabled terms.
  void add_sampled_penalties(bool want_gradient);
  // One quadrature sample and the piece it belongs to.
  struct Sample {
    Eigen::Vector3d p, v, a, j, s;  // position to snap
  };
  struct PieceSampling {
    double T = 0.0;           // piece duration
    double step = 0.0;        // T / kappa
    double step2 = 0.0;       // step^2
    double margin = 0.0;      // a_max h^2 / 8 (see add_sampled_penalties)
    double dmargin_dT = 0.0;
    double work_bound = 0.0;  // the samples' workspace radius: eps_h - margin - kWorkspaceAim
    double weight = 0.0;      // trapezoid weight times the step
  };
  // The sample's penalty value and its partials (p to snap; T through the margins).
  struct SampleGradient {
    double value = 0.0;
    Eigen::Vector3d dp, dv, da, dj, ds;
    double dT_margin = 0.0;
  };
  // What the cheap screen of a sample found may be violated: the terms to evaluate, and the
  // capsules the foot sphere (with the sampling margins) reaches, already measured.
  struct Screen {
    bool velocity = false, acceleration = false, workspace = false, floor = false;
    struct CapsuleHit {
      double distance = 0.0;  // foot point to capsule surface
      Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
      double margin = 0.0;    // sag plus chord margin
      double chord = 0.0;
      int capsule = 0;  // index into capsules_
    };
    std::array<CapsuleHit, kMaxOtherLegCapsules> capsules;
    int capsule_count = 0;
    FloorDip floor_dip;  // when `floor`
    bool any() const { return velocity || acceleration || workspace || floor || capsule_count > 0; }
  };
  // Adds the screened terms' weighted penalties to term_values_; false when none is active.
  bool sample_penalties(const Sample& x, const PieceSampling& piece, const Screen& screen,
                        SampleGradient* g);
  bool on(CostTerm t) const { return enabled_[static_cast<size_t>(t)]; }
  // The steps of add_sampled_penalties: a piece's step, margins and workspace bound for its
  // duration T; the capsules (bit k) whose box, grown by the reach with the margins, meets the
  // samples' box lo..hi; the reachable capsules measured at a sample point p with squared speed
  // v2 into the screen; a sample's weighted partials added to the piece's coefficient rows.
  PieceSampling piece_sampling(double T) const;
  unsigned reachable_capsules(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double v2_max,
                              const PieceSampling& piece) const;
  void screen_capsules(const Eigen::Vector3d& p, double v2, unsigned near_capsules,
                       const PieceSampling& piece, Screen* screen) const;
  // The reachable capsules' per-sample screen, for all `count` samples at once.
  void flag_capsules(unsigned near_capsules, const PieceSampling& piece,
                     const detail::SampleKernels& kernels, const detail::SampleArrays& arrays,
                     int count) const;
  // A sample's share of its piece duration's explicit gradient (the trapezoid weight omega).
  static double sample_time_gradient(const SampleGradient& g, const Sample& x, int j, int kappa,
                                     double omega, double weight, const Eigen::RowVector3d& c5);
  // The steps of evaluate_constraints: the rows written so far; one row (value, dc/dC on one
  // piece, explicit dc/dT) with its Jacobian row; every constraint at sample j of piece i.
  struct ConstraintRows {
    double* c;
    double* jacobian;  // may be null
    int row;
  };
  bool emit_row(ConstraintRows* rows, double value, int piece, const Eigen::Matrix<double, 6, 3>* dC,
                const Eigen::VectorXd* dT);
  bool emit_sample_constraints(ConstraintRows* rows, int i, int j,
                               const Eigen::Matrix<double, 6, 3>& ci, Eigen::VectorXd* dT);
  static void add_coefficient_gradient(const SampleGradient& g, double t, double weight,
                                       Eigen::Matrix<double, 6, 3>* gci);

  // A capsule of the other leg with what the screen needs precomputed.
  struct BoundedCapsule {
    Capsule capsule;
    double inv_8_reach;  // 1 / (8 (capsule radius + eps_r))
    Eigen::Vector3d axis;  // b - a
    double inv_length2;    // 1 / |b - a|^2, 0 for a sphere
  };

  SwingSpec spec_;
  Penalty penalty_;
  Formulation formulation_ = Formulation::penalty;
  std::vector<BoundedCapsule> capsules_;
  int pieces_ = 0;
  int per_segment_ = 0;
  int impact_piece_ = 0;
  int free_count_ = 0;
  int dimension_ = 0;
  double scale_ = 1.0;
  std::array<bool, kCostTermCount> enabled_{};
  std::array<double, kCostTermCount> term_values_{};

  Minco minco_;
  int accel_offset_ = 0;  // index of a_B / a_max in x (kick), or -1
  int free_offset_ = 0;   // index of the first free waypoint in x
  Eigen::Matrix3Xd q_, w_, alpha_;
  Minco::Gradient grad_;
  Eigen::VectorXd tau_, T_, dT_dtau_, gT_explicit_;
  Eigen::MatrixX3d gc_;
  // One piece's samples and their screens (detail::sample_arrays lays them out).
  std::vector<double> samples_;
};

}  // namespace stoft::planners
