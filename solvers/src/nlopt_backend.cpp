// The NLopt backends, both through the shared driver (nlopt_driver.cpp):
//
// "nlopt": LD_LBFGS (Luksan's limited-memory variable metric code). Kept as an independent
// reference for the in-tree L-BFGS: same options, same convergence tests where NLopt lets us
// apply them, different line search and update formula.
//
// "nlopt-slsqp": LD_SLSQP (Kraft's sequential least-squares quadratic programming) on the
// problem's hard constraints c(x) <= 0 and bounds, the NLopt counterpart of "ipopt-hard". SLSQP
// evaluates the constraints right after the objective at every point, with the Jacobian whenever
// it asks for the gradient; constraint calls are not counted in Summary::evaluations (which
// counts SmoothProblem::evaluate calls). A solve whose best point violates a constraint by more
// than Options::constraint_tolerance ends infeasible, whatever stopped it. Options::memory does
// not apply (SLSQP keeps a dense BFGS matrix).

#include <string_view>

#include "backends.h"
#include "nlopt_driver.h"

namespace stoft::solvers {
namespace {

class NloptBackend final : public Backend {
 public:
  NloptBackend(detail::NloptMethod method, std::string_view description)
      : method_(method), description_(description) {}
  std::string_view name() const override { return method_.backend; }
  std::string_view description() const override { return description_; }
  bool handles_constraints() const override { return method_.enforce_constraints; }
  // Both NLopt algorithms keep x inside the box.
  bool honours_bounds() const override { return true; }
  Summary solve(SmoothProblem& problem, const Options& options, Eigen::VectorXd& x) const override {
    return detail::nlopt_solve(problem, options, x, method_);
  }

 private:
  detail::NloptMethod method_;
  std::string_view description_;
};

}  // namespace

namespace detail {
const Backend& nlopt_backend() {
  static const NloptBackend backend(
      NloptMethod{.algorithm = NLOPT_LD_LBFGS,
                  .backend = "nlopt",
                  .algorithm_name = "LD_LBFGS",
                  .limited_memory = true},
      "NLopt LD_LBFGS (Luksan); honours simple bounds, ignores inequality constraints");
  return backend;
}

const Backend& nlopt_slsqp_backend() {
  static const NloptBackend backend(
      NloptMethod{.algorithm = NLOPT_LD_SLSQP,
                  .backend = "nlopt-slsqp",
                  .algorithm_name = "LD_SLSQP",
                  .enforce_constraints = true},
      "NLopt LD_SLSQP (Kraft); enforces inequality constraints (dense Jacobian) and simple "
      "bounds");
  return backend;
}
}  // namespace detail

}  // namespace stoft::solvers
