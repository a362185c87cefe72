// Schema tables of control/ (gait, swing gains, footholds, the controller, the SRB MPC). The
// fields the robot's description fills (hips, torque limits, the MPC's mass and inertia, leg
// geometry) are not settings: sim/ and the runtime overwrite them from the model.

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
    t.number("swing_joint_damping", &ControllerOptions::swing_joint_damping, "N m s/rad", 0.0, 100.0,
             "joint damping added to a swinging leg");
    t.number("max_position_error", &ControllerOptions::max_position_error, "m", 0.0, 10.0,
             "largest error the position reference may run ahead of the estimate", true);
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
    t.check([](const SrbMpcOptions& o, std::string* why) { return o.validate(why); });
    return t;
  }();
  return t;
}

}  // namespace stoft::config
