#include "stoft/solvers/problem.h"

#include <limits>

namespace stoft::solvers {

void SmoothProblem::bounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const {
  const int n = dimension();
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (lower != nullptr) lower->setConstant(n, -inf);
  if (upper != nullptr) upper->setConstant(n, inf);
}

}  // namespace stoft::solvers
