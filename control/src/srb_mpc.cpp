#include "stoft/control/srb_mpc.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace stoft::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;
using Matrix13 = Eigen::Matrix<double, kSrbStates, kSrbStates>;

// State layout.
constexpr int kTheta = 0;
constexpr int kP = 3;
constexpr int kOmega = 6;
constexpr int kV = 9;
constexpr int kG = 12;

double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Eigen::Matrix3d rot_z(double psi) {
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& r) {
  Eigen::Matrix3d s;
  s << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  return s;
}

bool fail(std::string* why, const char* field, const char* requirement, double got) {
  if (why != nullptr) {
    char buffer[200];
    std::snprintf(buffer, sizeof(buffer), "%s: %s (got %g)", field, requirement, got);
    *why = buffer;
  }
  return false;
}

bool positive(std::string* why, const char* field, double v) {
  return (std::isfinite(v) && v > 0.0) || fail(why, field, "must be a finite number > 0", v);
}
bool non_negative(std::string* why, const char* field, double v) {
  return (std::isfinite(v) && v >= 0.0) || fail(why, field, "must be a finite number >= 0", v);
}
bool non_negative3(std::string* why, const char* field, const Eigen::Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    if (!(std::isfinite(v[i]) && v[i] >= 0.0)) {
      return fail(why, field, "entries must be finite numbers >= 0", v[i]);
    }
  }
  return true;
}
bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

bool SrbMpcOptions::validate(std::string* why) const {
  if (!positive(why, "mass", mass)) return false;
  if (!inertia.allFinite() || (inertia - inertia.transpose()).cwiseAbs().maxCoeff() >
                                  1e-9 * std::max(1.0, inertia.cwiseAbs().maxCoeff())) {
    return fail(why, "inertia", "must be finite and symmetric", inertia(0, 1) - inertia(1, 0));
  }
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  if (!(eig.minCoeff() > 0.0)) return fail(why, "inertia", "must be positive definite", eig.minCoeff());
  if (!positive(why, "gravity", gravity)) return false;
  if (horizon < 1 || horizon > 50) return fail(why, "horizon", "must lie in [1, 50]", horizon);
  if (!positive(why, "dt", dt)) return false;
  if (!positive(why, "mu", mu)) return false;
  if (!non_negative(why, "mu_rot", mu_rot)) return false;
  if (!non_negative(why, "f_min", f_min)) return false;
  if (!positive(why, "f_max", f_max)) return false;
  if (!(f_min < f_max)) return fail(why, "f_min", "must be < f_max", f_min);
  if (!non_negative(why, "tau_max", tau_max)) return false;
  if (!non_negative(why, "toe_length", toe_length)) return false;
  if (!non_negative(why, "heel_length", heel_length)) return false;
  if (!non_negative3(why, "weight_orientation", weight_orientation)) return false;
  if (!non_negative3(why, "weight_position", weight_position)) return false;
  if (!non_negative3(why, "weight_angular_velocity", weight_angular_velocity)) return false;
  if (!non_negative3(why, "weight_velocity", weight_velocity)) return false;
  // R > 0 keeps the condensed H positive definite, which the in-tree solver needs.
  if (!positive(why, "weight_force", weight_force)) return false;
  if (!positive(why, "weight_moment", weight_moment)) return false;
  std::string qp_why;
  if (!qp.validate(&qp_why)) {
    if (why != nullptr) *why = "qp." + qp_why;
    return false;
  }
  return true;
}

Eigen::Vector3d euler_zyx(const Eigen::Matrix3d& r) {
  // R = Rz(yaw) Ry(pitch) Rx(roll)
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {roll, pitch, yaw};
}

SrbState make_srb_state(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& position,
                        const Eigen::Vector3d& angular_velocity, const Eigen::Vector3d& velocity) {
  SrbState s;
  s.orientation = euler_zyx(rotation);
  s.position = position;
  s.angular_velocity = angular_velocity;
  s.velocity = velocity;
  return s;
}

SrbState SrbMpcResult::predicted_state(int k) const {
  SrbState s;
  s.orientation = predicted.col(k).segment<3>(kTheta);
  s.position = predicted.col(k).segment<3>(kP);
  s.angular_velocity = predicted.col(k).segment<3>(kOmega);
  s.velocity = predicted.col(k).segment<3>(kV);
  return s;
}

SrbMpc::SrbMpc(const SrbMpcOptions& options) : options_(options) {
  if (!options_.validate(&invalid_)) {
    if (invalid_.empty()) invalid_ = "options: refused";
    return;
  }
  N_ = options_.horizon;
  n_max_ = N_ * kMpcFeet * kFootInputs;
  m_max_ = N_ * kMpcFeet * kFootRows;
  A_.assign(static_cast<std::size_t>(N_), Matrix13::Zero());
  B_.assign(static_cast<std::size_t>(N_), InputBlock(kSrbStates, 0));
  S_.assign(static_cast<std::size_t>((N_ + 1) * N_), InputBlock(kSrbStates, 0));
  W_.assign(static_cast<std::size_t>(N_ + 1), Matrix13::Zero());
  offset_.assign(static_cast<std::size_t>(N_), 0);
  count_.assign(static_cast<std::size_t>(N_), 0);
  for (auto& f : foot_offset_) f.assign(static_cast<std::size_t>(N_), -1);
  x_free_.setZero(kSrbStates, N_ + 1);
  x_ref_.setZero(kSrbStates, N_ + 1);
  lambda_.setZero(kSrbStates, N_ + 1);
  q_ << options_.weight_orientation, options_.weight_position, options_.weight_angular_velocity,
      options_.weight_velocity, 0.0;
  H_.setZero(n_max_, n_max_);
  g_.setZero(n_max_);
  A_qp_.setZero(m_max_, n_max_);
  lower_.setZero(m_max_);
  upper_.setZero(m_max_);
  x_lower_.setZero(n_max_);
  x_upper_.setZero(n_max_);
  u_.setZero(n_max_);
  pattern_start_.assign(static_cast<std::size_t>(m_max_) + 1, 0);
  pattern_columns_.assign(2 * static_cast<std::size_t>(m_max_), 0);
  result_.predicted.setZero(kSrbStates, N_ + 1);
  result_.summary.message.reserve(200);
  std::string why;
  solver_ = solvers::make_qp_solver(options_.qp, n_max_, m_max_, &why);
  if (solver_ == nullptr) invalid_ = "qp." + why;
}

bool SrbMpc::refuse(std::string message) {
  result_.ok = false;
  result_.summary = solvers::Summary{};
  result_.summary.termination = solvers::Termination::invalid_input;
  result_.summary.message = std::move(message);
  return false;
}

solvers::QpProblem SrbMpc::last_qp() const {
  return solvers::QpProblem{H_.topLeftCorner(n_, n_),     g_.head(n_),
                            A_qp_.topLeftCorner(m_, n_),  lower_.head(m_),
                            upper_.head(m_),              x_lower_.head(n_),
                            x_upper_.head(n_),
                            solvers::QpRowPattern{
                                std::span<const int>(pattern_start_.data(), m_ + 1),
                                std::span<const int>(pattern_columns_.data(), 2 * m_)}};
}

bool SrbMpc::update(const SrbState& state, const SrbReference& reference,
                    std::span<const MpcKnot> knots) {
  const Clock::time_point start = Clock::now();
  if (!invalid_.empty()) return refuse("options: " + invalid_);
  if (static_cast<int>(knots.size()) != N_) {
    char buffer[120];
    std::snprintf(buffer, sizeof(buffer), "knots: expected horizon = %d entries (got %zu)", N_,
                  knots.size());
    return refuse(buffer);
  }
  if (!finite3(state.orientation) || !finite3(state.position) ||
      !finite3(state.angular_velocity) || !finite3(state.velocity)) {
    return refuse("state: entries must be finite");
  }
  if (!finite3(reference.position) || !finite3(reference.velocity) ||
      !std::isfinite(reference.yaw) || !std::isfinite(reference.yaw_rate)) {
    return refuse("reference: entries must be finite");
  }
  // Variable layout: knot by knot, stance feet only.
  n_ = 0;
  for (int k = 0; k < N_; ++k) {
    const MpcKnot& knot = knots[static_cast<std::size_t>(k)];
    offset_[static_cast<std::size_t>(k)] = n_;
    for (int i = 0; i < kMpcFeet; ++i) {
      const MpcFoot& foot = knot.foot[static_cast<std::size_t>(i)];
      if (!foot.stance) {
        foot_offset_[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = -1;
        continue;
      }
      if (!finite3(foot.position) || !foot.rotation.allFinite()) {
        char buffer[120];
        std::snprintf(buffer, sizeof(buffer), "knots: knot %d foot %d pose is not finite", k, i);
        return refuse(buffer);
      }
      foot_offset_[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = n_;
      n_ += kFootInputs;
    }
    count_[static_cast<std::size_t>(k)] = n_ - offset_[static_cast<std::size_t>(k)];
  }
  if (n_ == 0) return refuse("knots: no foot is in stance at any knot");
  m_ = n_ / kFootInputs * kFootRows;

  build_dynamics(state, reference, knots);
  condense();
  build_constraints();

  const Clock::time_point solve_start = Clock::now();
  auto u = u_.head(n_);
  result_.summary = solver_->solve(last_qp(), u);
  result_.qp_solve_us =
      std::chrono::duration<double, std::micro>(Clock::now() - solve_start).count();
  result_.variables = n_;
  result_.rows = m_;
  result_.ok = result_.summary.termination == solvers::Termination::converged;
  if (result_.ok) {
    result_.predicted.col(0) = x_free_.col(0);
    for (int k = 0; k < N_; ++k) {
      const int nk = count_[static_cast<std::size_t>(k)];
      result_.predicted.col(k + 1) = A_[static_cast<std::size_t>(k)] * result_.predicted.col(k);
      if (nk > 0) {
        result_.predicted.col(k + 1).noalias() +=
            B_[static_cast<std::size_t>(k)] * u_.segment(offset_[static_cast<std::size_t>(k)], nk);
      }
    }
    for (int i = 0; i < kMpcFeet; ++i) {
      const int o = foot_offset_[static_cast<std::size_t>(i)][0];
      if (o < 0) {
        result_.force[static_cast<std::size_t>(i)].setZero();
        result_.moment[static_cast<std::size_t>(i)].setZero();
        continue;
      }
      const Eigen::Matrix3d& rf = knots[0].foot[static_cast<std::size_t>(i)].rotation;
      result_.force[static_cast<std::size_t>(i)] = u_.segment<3>(o);
      result_.moment[static_cast<std::size_t>(i)] = u_[o + 3] * rf.col(1) + u_[o + 4] * rf.col(2);
    }
  }
  result_.update_us = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  return result_.ok;
}

void SrbMpc::build_dynamics(const SrbState& state, const SrbReference& reference,
                            std::span<const MpcKnot> knots) {
  const double dt = options_.dt;
  const double psi0 = state.orientation.z();
  const double rate = reference.yaw_rate;
  // The reference yaw is taken on the branch nearest the measured yaw.
  const double yaw_ref0 = psi0 + wrap_angle(reference.yaw - psi0);
  const Eigen::Vector3d v_ref(reference.velocity.x(), reference.velocity.y(), 0.0);

  SrbVector x0;
  x0 << state.orientation, state.position, state.angular_velocity, state.velocity,
      -options_.gravity;
  x_free_.col(0) = x0;

  // References x_ref_0..x_ref_N: velocity rotating with the reference yaw, position integrated
  // at each interval's midpoint heading.
  x_ref_.col(0) << 0.0, 0.0, yaw_ref0, reference.position, 0.0, 0.0, rate, v_ref,
      -options_.gravity;
  for (int k = 1; k <= N_; ++k) {
    const Eigen::Vector3d p_prev = x_ref_.col(k - 1).segment<3>(kP);
    const Eigen::Vector3d p = p_prev + dt * (rot_z(rate * (k - 0.5) * dt) * v_ref);
    x_ref_.col(k) << 0.0, 0.0, yaw_ref0 + rate * k * dt, p.x(), p.y(), reference.position.z(),
        0.0, 0.0, rate, rot_z(rate * k * dt) * v_ref, -options_.gravity;
  }

  const double dt2 = 0.5 * dt * dt;
  for (int k = 0; k < N_; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    const Eigen::Matrix3d rz = rot_z(psi0 + rate * k * dt);
    const Eigen::Matrix3d inertia_world = rz * options_.inertia * rz.transpose();
    const Eigen::Matrix3d inertia_inv = inertia_world.inverse();
    // Continuous A (nilpotent): Theta <- omega, p <- v, v_z <- g.
    Matrix13 ac = Matrix13::Zero();
    ac.block<3, 3>(kTheta, kOmega) = rz.transpose();
    ac.block<3, 3>(kP, kV).setIdentity();
    ac(kV + 2, kG) = 1.0;
    A_[kk] = Matrix13::Identity() + dt * ac + dt2 * (ac * ac);

    const int nk = count_[kk];
    InputBlock& b = B_[kk];
    b.setZero(kSrbStates, nk);
    // CoM at knot k, as far as the moment arms are concerned.
    const Eigen::Vector3d com = state.position + (x_ref_.col(k).segment<3>(kP) - reference.position);
    for (int i = 0; i < kMpcFeet; ++i) {
      const int o = foot_offset_[static_cast<std::size_t>(i)][kk];
      if (o < 0) continue;
      const int c = o - offset_[kk];
      const MpcFoot& foot = knots[kk].foot[static_cast<std::size_t>(i)];
      const Eigen::Vector3d r = foot.position - com;
      b.block<3, 3>(kOmega, c) = inertia_inv * skew(r);
      b.block<3, 1>(kOmega, c + 3) = inertia_inv * foot.rotation.col(1);
      b.block<3, 1>(kOmega, c + 4) = inertia_inv * foot.rotation.col(2);
      b.block<3, 3>(kV, c) = Eigen::Matrix3d::Identity() / options_.mass;
    }
    // ZOH: B dt + A B dt^2/2 (A^2 B = 0). A B moves the omega rows into Theta, the v rows into p.
    InputBlock ab(kSrbStates, nk);
    ab.noalias() = ac * b;
    b = dt * b + dt2 * ab;
    x_free_.col(k + 1).noalias() = A_[kk] * x_free_.col(k);
  }
}

void SrbMpc::condense() {
  const auto N = static_cast<std::size_t>(N_);
  const auto S = [&](int k, int j) -> InputBlock& {
    return S_[static_cast<std::size_t>(k) * N + static_cast<std::size_t>(j)];
  };
  // Responses S(k, j) of x_k to u_j for j < k <= N.
  for (int j = 0; j < N_; ++j) {
    S(j + 1, j) = B_[static_cast<std::size_t>(j)];
    for (int k = j + 1; k < N_; ++k) {
      InputBlock& next = S(k + 1, j);
      next.resize(kSrbStates, count_[static_cast<std::size_t>(j)]);
      next.noalias() = A_[static_cast<std::size_t>(k)] * S(k, j);
    }
  }
  // W_k = Q + A_k' W_{k+1} A_k (the weight x_k carries into the rest of the horizon), and the
  // gradient recursion lambda_k = Q e_k + A_k' lambda_{k+1} with e the free response's error.
  const auto Q = q_.asDiagonal();
  W_[N].setZero();
  W_[N].diagonal() = q_;
  lambda_.col(N_) = Q * (x_free_.col(N_) - x_ref_.col(N_));
  for (int k = N_ - 1; k >= 1; --k) {
    const auto kk = static_cast<std::size_t>(k);
    Matrix13 aw;
    aw.noalias() = A_[kk].transpose() * W_[kk + 1];
    W_[kk].noalias() = aw * A_[kk];
    W_[kk].diagonal() += q_;
    lambda_.col(k) = Q * (x_free_.col(k) - x_ref_.col(k));
    lambda_.col(k).noalias() += A_[kk].transpose() * lambda_.col(k + 1);
  }

  for (int i = 0; i < N_; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    const int ni = count_[ii];
    if (ni == 0) continue;
    const int oi = offset_[ii];
    InputRowBlock bw(ni, kSrbStates);
    bw.noalias() = B_[ii].transpose() * W_[ii + 1];
    auto diagonal = H_.block(oi, oi, ni, ni);
    diagonal.noalias() = bw * B_[ii];
    for (int c = 0; c < ni; ++c) {
      diagonal(c, c) += (c % kFootInputs) < 3 ? options_.weight_force : options_.weight_moment;
    }
    g_.segment(oi, ni).noalias() = B_[ii].transpose() * lambda_.col(i + 1);
    if (options_.regularize_about_weight) {
      // -R u_w: each stance foot's f_z carries its share of the weight.
      const double share = options_.mass * options_.gravity / (ni / kFootInputs);
      for (int c = 2; c < ni; c += kFootInputs) g_[oi + c] -= options_.weight_force * share;
    }
    for (int j = 0; j < i; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      const int nj = count_[jj];
      if (nj == 0) continue;
      auto block = H_.block(oi, offset_[jj], ni, nj);
      block.noalias() = bw * S(i + 1, j);
      H_.block(offset_[jj], oi, nj, ni) = block.transpose();
    }
  }
}

void SrbMpc::build_constraints() {
  A_qp_.topLeftCorner(m_, n_).setZero();
  const double mu = options_.mu;
  int row = 0;
  for (int k = 0; k < N_; ++k) {
    for (int i = 0; i < kMpcFeet; ++i) {
      const int o = foot_offset_[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      if (o < 0) continue;
      const int fx = o;
      const int fy = o + 1;
      const int fz = o + 2;
      const int ty = o + 3;
      const int tz = o + 4;
      // (variable, coefficient of f_z, lower, upper): v + c f_z in [lower, upper]
      const struct {
        int v;
        double c;
        double lo;
        double hi;
      } rows[kFootRows] = {
          {fx, -mu, -kInf, 0.0},  // f_x <= mu f_z
          {fx, mu, 0.0, kInf},    // -f_x <= mu f_z
          {fy, -mu, -kInf, 0.0},
          {fy, mu, 0.0, kInf},
          {ty, options_.toe_length, 0.0, kInf},     // centre of pressure behind the toe
          {ty, -options_.heel_length, -kInf, 0.0},  // and ahead of the heel
          {tz, -options_.mu_rot, -kInf, 0.0},       // torsional friction
          {tz, options_.mu_rot, 0.0, kInf},
      };
      for (const auto& r : rows) {
        A_qp_(row, r.v) = 1.0;
        A_qp_(row, fz) = r.c;
        pattern_columns_[2 * static_cast<std::size_t>(row)] = r.v;
        pattern_columns_[2 * static_cast<std::size_t>(row) + 1] = fz;
        pattern_start_[static_cast<std::size_t>(row) + 1] = 2 * (row + 1);
        lower_[row] = r.lo;
        upper_[row] = r.hi;
        ++row;
      }
      x_lower_.segment<kFootInputs>(o) << -kInf, -kInf, options_.f_min, -options_.tau_max, -kInf;
      x_upper_.segment<kFootInputs>(o) << kInf, kInf, options_.f_max, options_.tau_max, kInf;
    }
  }
}

}  // namespace stoft::control
