// Schema tables of control/ (gait, swing gains, footholds, the estimator, the controller, the
// SRB MPC and its QP). The fields the robot's description fills (hips, torque limits, the
// MPC's mass and inertia, leg geometry) are not settings: sim/ and the runtime overwrite them
// from the model.

#include "stoft/config/control_tables.h"

namespace stoft::config {

using namespace stoft::control;

const Table<GaitOptions>& gait_table() {
  static const Table<GaitOptions> t = [] {
    Table<GaitOptions> t;
    t.number("swing_duration", &GaitOptions::swing_duration, "s", 0.0, 10.0,
             "regular swing duration threshold", true);
    t.number("stance_duration", &GaitOptions::stance_duration, "s", 0.0, 10.0,
             "stance duration threshold, from touchdown", true);
    t.number("stance_hold_duration", &GaitOptions::stance_hold_duration, "s", 0.0, 10.0,
             "stance-hold threshold");
    t.check([](const GaitOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

const Table<SwingGains>& swing_gains_table() {
  static const Table<SwingGains> t = [] {
    Table<SwingGains> t;
    t.vector3("kp", &SwingGains::kp, "N/m", 0.0, 1e6, "swing Cartesian PD: position gains per axis");
    t.vector3("kd", &SwingGains::kd, "N s/m", 0.0, 1e5, "swing Cartesian PD: velocity gains per axis");
    t.vector3("kr", &SwingGains::kr, "N m/rad", 0.0, 1e5, "swing foot orientation gains per axis");
    t.vector3("kw", &SwingGains::kw, "N m s/rad", 0.0, 1e4, "swing foot angular velocity gains per axis");
    return t;
  }();
  return t;
}

const Table<FootholdOptions>& foothold_table() {
  static const Table<FootholdOptions> t = [] {
    Table<FootholdOptions> t;
    t.number("raibert_gain", &FootholdOptions::raibert_gain, "s", 0.0, 2.0,
             "k_f of the Raibert rule p + v dt / 2 + k_f (v - v_des)");
    t.number("max_step", &FootholdOptions::max_step, "m", 0.0, 2.0,
             "largest foothold distance from the hip's neutral point", true);
    t.number("min_lateral", &FootholdOptions::min_lateral, "m", 0.0, 1.0,
             "smallest lateral foothold distance from the centre line");
    t.check([](const FootholdOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

const Table<EstimatorOptions>& estimator_table() {
  static const Table<EstimatorOptions> t = [] {
    Table<EstimatorOptions> t;
    t.number("position_noise", &EstimatorOptions::position_noise, "m/s^2/sqrt(Hz)", 0.0, 1e3,
             "kf process noise: white acceleration on the base position's integrator", true);
    t.number("acceleration_noise", &EstimatorOptions::acceleration_noise, "m/s^2/sqrt(Hz)", 0.0, 1e3,
             "kf process noise: white acceleration on the base velocity", true);
    t.number("stance_foot_noise", &EstimatorOptions::stance_foot_noise, "m/sqrt(s)", 0.0, 1e3,
             "kf process noise: random walk of a foot in contact", true);
    t.number("swing_foot_noise", &EstimatorOptions::swing_foot_noise, "m/sqrt(s)", 0.0, 1e6,
             "kf process noise: random walk of a foot in the air", true);
    t.number("kinematics_noise", &EstimatorOptions::kinematics_noise, "m", 0.0, 10.0,
             "kf measurement: foot position from the leg kinematics (sigma)", true);
    t.number("velocity_noise", &EstimatorOptions::velocity_noise, "m/s", 0.0, 10.0,
             "kf measurement: base velocity from a standing foot (sigma)", true);
    t.number("height_noise", &EstimatorOptions::height_noise, "m", 0.0, 10.0,
             "kf measurement: a standing foot's height (sigma)", true);
    t.number("ground_height", &EstimatorOptions::ground_height, "m", -10.0, 10.0,
             "height of a standing foot's contact point above the ground");
    return t;
  }();
  return t;
}

const Table<solvers::QpOptions>& qp_table() {
  static const Table<solvers::QpOptions> t = [] {
    using solvers::QpOptions;
    Table<QpOptions> t;
    t.add(KeyInfo{"backend", Kind::choice, "", -kUnbounded, kUnbounded, false, false,
                  solvers::qp_backend_names(), "the MPC's QP solver (stoft sim --qp)"},
          [](const QpOptions& o) { return Json(o.backend); },
          [](QpOptions& o, const Json& v) { o.backend = v.get<std::string>(); });
    t.integer("max_iterations", &QpOptions::max_iterations, "", 1, 1e6,
              "active-set changes (in-tree) or interior-point iterations (ipopt) per solve");
    t.number("constraint_tolerance", &QpOptions::constraint_tolerance, "", 0.0, 1.0,
             "a row counts as violated past this (the MPC's rows are in N)", true);
    t.number("optimality_tolerance", &QpOptions::optimality_tolerance, "", 0.0, 1.0,
             "ipopt: the scaled KKT error it stops at", true);
    t.boolean("warm_start", &QpOptions::warm_start,
              "in-tree backends start from the previous solve's active set");
    t.check([](const QpOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

const Table<ControllerOptions>& controller_table() {
  static const Table<ControllerOptions> t = [] {
    Table<ControllerOptions> t;
    t.integer("mpc_every", &ControllerOptions::mpc_every, "ticks", 1, 1000,
              "the MPC is solved every this many control ticks");
    t.integer("mpc_horizon", &ControllerOptions::mpc_horizon, "knots", 1, kMaxHorizon,
              "knots of the contact schedule handed to the MPC");
    t.number("mpc_knot_dt", &ControllerOptions::mpc_knot_dt, "s", 0.0, 1.0,
             "time between contact-schedule knots", true);
    t.mount("gait", &ControllerOptions::gait, gait_table());
    t.choice<SwingPlanner>(
        "swing_planner", &ControllerOptions::swing_planner, {"stoft", "bezier"},
        [](SwingPlanner p) { return std::string(to_string(p)); },
        [](const std::string& s) { return *swing_planner_from_string(s); },
        "walking swing planner");
    t.number("swing_height", &ControllerOptions::swing_height, "m", 0.0, 1.0,
             "walking swing apex above the higher end");
    t.mount("foothold", &ControllerOptions::foothold, foothold_table());
    t.mount("swing_gains", &ControllerOptions::swing_gains, swing_gains_table());
    // The estimator's noise model; its kind (truth or kf) is each command's own key.
    t.mount("estimator", &ControllerOptions::estimator, estimator_table());
    t.number("swing_joint_damping", &ControllerOptions::swing_joint_damping, "N m s/rad", 0.0, 100.0,
             "joint damping added to a swinging leg");
    t.number("max_position_error", &ControllerOptions::max_position_error, "m", 0.0, 10.0,
             "largest error the position reference may run ahead of the estimate", true);
    t.number("balance_step_speed", &ControllerOptions::balance_step_speed, "m/s", 0.0, 10.0,
             "a standing robot steps in place while its base runs off faster than this (0: never)");
    t.check([](const ControllerOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

const Table<SrbMpcOptions>& mpc_table() {
  static const Table<SrbMpcOptions> t = [] {
    Table<SrbMpcOptions> t;
    t.number("mu", &SrbMpcOptions::mu, "", 0.0, 5.0, "translational friction, pyramid half-width", true);
    t.number("mu_rot", &SrbMpcOptions::mu_rot, "m", 0.0, 1.0, "torsional friction |tau_z| <= mu_rot f_z");
    t.number("f_min", &SrbMpcOptions::f_min, "N", 0.0, 1e4, "lower bound on each stance f_z");
    t.number("f_max", &SrbMpcOptions::f_max, "N", 0.0, 1e5, "upper bound on each stance f_z", true);
    t.number("tau_max", &SrbMpcOptions::tau_max, "N m", 0.0, 1e4, "ankle pitch torque bound");
    t.vector3("weight_orientation", &SrbMpcOptions::weight_orientation, "", 0.0, 1e8,
              "Q: roll, pitch, yaw");
    t.vector3("weight_position", &SrbMpcOptions::weight_position, "", 0.0, 1e8, "Q: CoM position");
    t.vector3("weight_angular_velocity", &SrbMpcOptions::weight_angular_velocity, "", 0.0, 1e8,
              "Q: angular velocity");
    t.vector3("weight_velocity", &SrbMpcOptions::weight_velocity, "", 0.0, 1e8, "Q: CoM velocity");
    t.number("weight_force", &SrbMpcOptions::weight_force, "1/N^2", 0.0, 1e3, "R: each force component");
    t.number("weight_moment", &SrbMpcOptions::weight_moment, "1/(N m)^2", 0.0, 1e3, "R: tau_y and tau_z");
    t.boolean("regularize_about_weight", &SrbMpcOptions::regularize_about_weight,
              "R penalizes u - u_weight (true) or u itself (the paper's)");
    t.mount("qp", &SrbMpcOptions::qp, qp_table());
    t.check([](const SrbMpcOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

const Table<BipedControllerOptions>& biped_controller_table() {
  static const Table<BipedControllerOptions> t = [] {
    Table<BipedControllerOptions> t;
    t.mount("controller", &BipedControllerOptions::controller, controller_table());
    t.mount("mpc", &BipedControllerOptions::mpc, mpc_table());
    return t;
  }();
  return t;
}

}  // namespace stoft::config
