// Schema table of solvers/ (Options; the iteration callback and history are not settings).

#include "stoft/config/tables.h"
#include "stoft/solvers/registry.h"

namespace stoft::config {

const Table<solvers::Options>& solver_table() {
  static const Table<solvers::Options> t = [] {
    using solvers::Options;
    Table<Options> t;
    t.add(KeyInfo{"backend", Kind::choice, "", -kUnbounded, kUnbounded, false, false,
                  solvers::backend_names(), "solver backend of the swing plan"},
          [](const Options& o) { return Json(o.backend); },
          [](Options& o, const Json& v) { o.backend = v.get<std::string>(); });
    t.integer("max_iterations", &Options::max_iterations, "", 1, 1e6, "iteration cap");
    t.integer("max_evaluations", &Options::max_evaluations, "", 1, 1e7,
              "cap on cost evaluations, line-search trials included");
    t.number("gradient_tolerance", &Options::gradient_tolerance, "", 0.0, 1.0,
             "converged when |g|_inf <= this * max(1, |x|_inf)");
    t.number("relative_cost_tolerance", &Options::relative_cost_tolerance, "", 0.0, 1.0,
             "converged when the relative cost decrease over `past` iterations is below this");
    t.integer("past", &Options::past, "", 1, 1000, "iterations back for the relative decrease test");
    t.number("time_limit_s", &Options::time_limit_s, "s", 0.0, 3600.0,
             "wall-time limit of one solve (0: none)");
    t.integer("memory", &Options::memory, "", 1, 1000, "(s, y) pairs of limited-memory methods");
    t.number("armijo", &Options::armijo, "", 0.0, 1.0, "line search sufficient decrease c1", true, true);
    t.number("wolfe", &Options::wolfe, "", 0.0, 1.0, "line search curvature c2", true, true);
    t.integer("max_line_search", &Options::max_line_search, "", 1, 1000, "trials per line search");
    t.number("constraint_tolerance", &Options::constraint_tolerance, "", 0.0, 1.0,
             "constrained backends: accepted max constraint violation", true);
    t.check([](const Options& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

}  // namespace stoft::config
