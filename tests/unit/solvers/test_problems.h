#pragma once
// Test problems shared by the solver test files, each with what it is for. Gradients (and
// constraint Jacobians) are checked against central differences in the tests.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>

#include "stoft/solvers/problem.h"

namespace stoft::solvers::problems {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Counts calls independently of the backend's own bookkeeping.
class CountingProblem : public SmoothProblem {
 public:
  int calls = 0;
};

// 0.5 x'Ax - b'x with SPD A = M M' + n I; minimizer A^-1 b, minimum -0.5 b'A^-1 b.
class Quadratic final : public CountingProblem {
 public:
  explicit Quadratic(int n, unsigned seed = 7) : a_(n, n), b_(n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) m(i, j) = uniform(rng);
      b_[i] = 3.0 * uniform(rng);
    }
    a_ = m * m.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  }
  int dimension() const override { return static_cast<int>(b_.size()); }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Zero(b_.size()); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    const Eigen::Map<const Eigen::VectorXd> v(x, b_.size());
    const Eigen::VectorXd av = a_ * v;
    *value = 0.5 * v.dot(av) - b_.dot(v);
    if (gradient != nullptr) Eigen::Map<Eigen::VectorXd>(gradient, b_.size()) = av - b_;
    return true;
  }
  Eigen::VectorXd minimizer() const { return a_.ldlt().solve(b_); }
  double minimum() const { return -0.5 * b_.dot(minimizer()); }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd b_;
};

class Rosenbrock final : public CountingProblem {
 public:
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(-1.2, 1.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    const double a = 1.0 - x[0];
    const double b = x[1] - x[0] * x[0];
    *value = a * a + 100.0 * b * b;
    if (gradient != nullptr) {
      gradient[0] = -2.0 * a - 400.0 * x[0] * b;
      gradient[1] = 200.0 * b;
    }
    return true;
  }
};

// Pseudo-Huber in x0 plus a quadratic in x1, minimizer (1.9, 0), undefined for x0 > 2. Far from
// the minimizer the curvature is tiny, so quasi-Newton steps overshoot into the undefined region
// and the backend has to shorten them.
class PartialDomain final : public CountingProblem {
 public:
  int refusals = 0;
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(-10.0, 3.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    if (x[0] > 2.0) {
      ++refusals;
      return false;
    }
    const double u = x[0] - 1.9;
    const double r = std::sqrt(1.0 + u * u);
    *value = r + x[1] * x[1];
    if (gradient != nullptr) {
      gradient[0] = u / r;
      gradient[1] = 2.0 * x[1];
    }
    return true;
  }
};

// sum_i 0.5 (x_i - c_i)^2 + 5 max(x_i - 0.5, 0)^2: piecewise quadratic, C1 with a jump in the
// curvature (1 -> 11) at x_i = 0.5, the kind of kink a sampled penalty integral produces.
// Minimizer per coordinate: c_i when c_i <= 0.5, else (c_i + 5) / 11.
class PiecewiseQuadratic final : public CountingProblem {
 public:
  PiecewiseQuadratic() : c_(1.0, 2.0, -1.0, 0.3) {}
  int dimension() const override { return 4; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector4d(-3.0, 4.0, 2.0, 0.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    double f = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double e = x[i] - c_[i];
      const double over = std::max(x[i] - 0.5, 0.0);
      f += 0.5 * e * e + 5.0 * over * over;
      if (gradient != nullptr) gradient[i] = e + 10.0 * over;
    }
    *value = f;
    return true;
  }
  Eigen::Vector4d minimizer() const {
    Eigen::Vector4d x;
    for (int i = 0; i < 4; ++i) x[i] = c_[i] <= 0.5 ? c_[i] : (c_[i] + 5.0) / 11.0;
    return x;
  }

 private:
  Eigen::Vector4d c_;
};

// Smooth but with a C2 kink (max(x,0)^3) at the minimizer's doorstep, coupled through a
// quadratic. Its minimizer has no closed form; the stationarity residual is the check.
class CubicKink final : public CountingProblem {
 public:
  int dimension() const override { return 3; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector3d(2.0, -2.0, 1.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    double f = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double p = std::max(x[i], 0.0);
      const double e = x[i] - 1.0;
      f += p * p * p + 0.5 * e * e;
      if (gradient != nullptr) gradient[i] = 3.0 * p * p + e;
    }
    const double coupling = x[0] - x[1];
    f += 0.25 * coupling * coupling;
    if (gradient != nullptr) {
      gradient[0] += 0.5 * coupling;
      gradient[1] -= 0.5 * coupling;
    }
    *value = f;
    return true;
  }
};

// Refuses everything with x0 > 2, started at x0 = 3.
class FailsAtStart final : public CountingProblem {
 public:
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(3.0, 0.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    if (x[0] > 2.0) return false;
    *value = x[0] * x[0] + x[1] * x[1];
    if (gradient != nullptr) {
      gradient[0] = 2.0 * x[0];
      gradient[1] = 2.0 * x[1];
    }
    return true;
  }
};

class NanAtStart final : public CountingProblem {
 public:
  int dimension() const override { return 1; }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Constant(1, 1.0); }
  bool evaluate(const double*, double* value, double* gradient) override {
    ++calls;
    *value = kNaN;
    if (gradient != nullptr) gradient[0] = 0.0;
    return true;
  }
};

class Throws final : public CountingProblem {
 public:
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(-1.2, 1.0); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    if (calls > 3) throw std::runtime_error("model blew up");
    return rosenbrock_.evaluate(x, value, gradient);
  }

 private:
  Rosenbrock rosenbrock_;
};

// f = |x|^2 reporting the negated gradient: every "descent" direction climbs, so no line search
// can succeed and the honest outcome is `failed`, not a claim of convergence.
class WrongGradient final : public CountingProblem {
 public:
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return Eigen::Vector2d(1.0, -0.5); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    *value = x[0] * x[0] + x[1] * x[1];
    if (gradient != nullptr) {
      gradient[0] = -2.0 * x[0];
      gradient[1] = -2.0 * x[1];
    }
    return true;
  }
};

// f = -x: unbounded below, with a slope that never flattens enough for weak Wolfe.
class UnboundedBelow final : public CountingProblem {
 public:
  int dimension() const override { return 1; }
  Eigen::VectorXd initial_point() const override { return Eigen::VectorXd::Zero(1); }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    *value = -x[0];
    if (gradient != nullptr) gradient[0] = -1.0;
    return true;
  }
};

// |x - target|^2 subject to x0 + x1 <= 1: the projection of the target onto the half plane
// (when the target lies beyond it; the multiplier is then target0 + target1 - 1).
class HalfPlane : public CountingProblem {
 public:
  HalfPlane(Eigen::Vector2d target, Eigen::Vector2d start) : target_(target), start_(start) {}
  int dimension() const override { return 2; }
  Eigen::VectorXd initial_point() const override { return start_; }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    const Eigen::Vector2d e = Eigen::Map<const Eigen::Vector2d>(x) - target_;
    *value = e.squaredNorm();
    if (gradient != nullptr) Eigen::Map<Eigen::Vector2d>{gradient} = 2.0 * e;
    return true;
  }
  int constraint_count() const override { return 1; }
  bool evaluate_constraints(const double* x, double* c, double* jacobian) override {
    c[0] = x[0] + x[1] - 1.0;
    if (jacobian != nullptr) jacobian[0] = jacobian[1] = 1.0;
    return true;
  }
  Eigen::Vector2d projection() const {
    const double excess = std::max(target_.sum() - 1.0, 0.0);
    return target_ - Eigen::Vector2d::Constant(0.5 * excess);
  }

 private:
  Eigen::Vector2d target_;
  Eigen::Vector2d start_;
};

// sum_i (x_i - 1)^2 within a box (+-infinity entries: unbounded).
class BoxedSquares final : public CountingProblem {
 public:
  BoxedSquares(Eigen::VectorXd start, Eigen::VectorXd lower, Eigen::VectorXd upper)
      : start_(std::move(start)), lower_(std::move(lower)), upper_(std::move(upper)) {}
  int dimension() const override { return static_cast<int>(start_.size()); }
  Eigen::VectorXd initial_point() const override { return start_; }
  bool evaluate(const double* x, double* value, double* gradient) override {
    ++calls;
    const Eigen::Map<const Eigen::VectorXd> v(x, start_.size());
    *value = (v.array() - 1.0).square().sum();
    if (gradient != nullptr) {
      Eigen::Map<Eigen::VectorXd>(gradient, start_.size()) = 2.0 * (v.array() - 1.0);
    }
    return true;
  }
  void bounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const override {
    *lower = lower_;
    *upper = upper_;
  }

 private:
  Eigen::VectorXd start_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
};

}  // namespace stoft::solvers::problems
