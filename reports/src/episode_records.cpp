#include "stoft/reports/episode_records.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "stoft/reports/number_text.h"

namespace stoft::reports {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

nlohmann::ordered_json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json optional_number(const std::optional<double>& x) {
  return x ? number_or_null(*x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json vector_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

}  // namespace

nlohmann::ordered_json episode_json(double angle_deg, const sim::FootKickResult& r) {
  nlohmann::ordered_json j;
  j["angle"] = angle_deg;
  j["distance"] = r.distance;
  j["planner"] = std::string(planners::to_string(r.planner));
  j["foot"] = std::string(planners::to_string(r.foot));
  j["strategy"] = std::string(planners::to_string(r.style));
  j["plan_status"] = std::string(planners::to_string(r.plan_status));
  j["planned_impact_speed"] = number_or_null(r.planned_impact_speed);
  j["measured_impact_speed"] = number_or_null(r.measured_impact_speed);
  j["ball_speed_after"] = number_or_null(r.ball_speed_after);
  j["predicted_ball_speed"] = number_or_null(r.predicted_ball_speed);
  j["crossing_y"] = optional_number(r.crossing_y);
  j["crossing_z"] = optional_number(r.crossing_z);
  j["scored"] = r.scored;
  j["seed"] = r.seed;
  j["outcome"] = std::string(sim::to_string(r.outcome));
  j["planned_impact_time"] = number_or_null(r.planned_impact_time);
  j["measured_impact_time"] = number_or_null(r.measured_impact_time);
  j["ball_direction_error_deg"] = number_or_null(r.ball_direction_error / kDegree);
  j["noise"] = {
      {"ball_offset_x", r.ball_offset.x()},
      {"ball_offset_y", r.ball_offset.y()},
      {"restitution", r.restitution},
      {"rolling_deceleration", r.rolling_deceleration},
      {"sliding_friction", r.sliding_friction},
  };
  j["strategy_reason"] = r.strategy_reason;
  j["plan_reason"] = r.plan_reason;
  j["sim_time"] = r.sim_time;
  j["mujoco_warnings"] = r.warnings;
  return j;
}

const std::vector<std::string>& episode_csv_columns() {
  static const std::vector<std::string> columns = {
      "angle", "distance", "planner", "foot", "strategy", "plan_status",
      "planned_impact_speed", "measured_impact_speed", "ball_speed_after",
      "predicted_ball_speed", "crossing_y", "crossing_z", "scored", "seed", "outcome",
      "planned_impact_time", "measured_impact_time", "ball_direction_error_deg",
      "ball_offset_x", "ball_offset_y", "restitution", "rolling_deceleration",
      "sliding_friction"};
  return columns;
}

std::string episode_csv_row(double angle_deg, const sim::FootKickResult& r) {
  auto num = [](double x) { return std::isfinite(x) ? format_number(x) : std::string(); };
  auto opt = [&num](const std::optional<double>& x) { return x ? num(*x) : std::string(); };
  const std::string fields[] = {
      num(angle_deg),
      num(r.distance),
      std::string(planners::to_string(r.planner)),
      std::string(planners::to_string(r.foot)),
      std::string(planners::to_string(r.style)),
      std::string(planners::to_string(r.plan_status)),
      num(r.planned_impact_speed),
      num(r.measured_impact_speed),
      num(r.ball_speed_after),
      num(r.predicted_ball_speed),
      opt(r.crossing_y),
      opt(r.crossing_z),
      r.scored ? "1" : "0",
      std::to_string(r.seed),
      std::string(sim::to_string(r.outcome)),
      num(r.planned_impact_time),
      num(r.measured_impact_time),
      num(r.ball_direction_error / kDegree),
      num(r.ball_offset.x()),
      num(r.ball_offset.y()),
      num(r.restitution),
      num(r.rolling_deceleration),
      num(r.sliding_friction),
  };
  std::string row;
  for (const auto& f : fields) row += (row.empty() ? "" : ",") + f;
  return row;
}

nlohmann::ordered_json robot_episode_json(double angle_deg, const sim::RobotKickResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = "kick";
  j["approach"] = std::string(sim::to_string(r.approach));
  j["estimator"] = std::string(control::to_string(r.estimator));
  const nlohmann::ordered_json shot = episode_json(angle_deg, r.shot);
  for (auto it = shot.begin(); it != shot.end(); ++it) j[it.key()] = it.value();
  j["kick_phase"] = r.kick_phase;
  j["refusal"] = r.refusal;
  j["fell"] = r.fell;
  j["fall_time"] = r.fell ? nlohmann::ordered_json(r.fall_time) : nlohmann::ordered_json(nullptr);
  j["stood_after"] = r.stood_after;
  j["peak_tilt_after_deg"] = r.peak_tilt_after / kDegree;
  j["velocity_disturbance"] = r.velocity_disturbance;
  j["settle_time"] = number_or_null(r.settle_time);
  j["max_heading_change_deg"] = r.max_heading_change / kDegree;
  j["swing_duration"] = r.swing_duration;
  j["single_support"] = r.single_support;
  j["planned_swing_time"] = r.planned_swing_time;
  j["planned_impact_point"] = vector_json(r.planned_impact_point);
  j["measured_impact_point"] = vector_json(r.measured_impact_point);
  j["impact_point_error"] = number_or_null(r.impact_point_error);
  j["impact_speed_error"] = number_or_null(r.impact_speed_error);
  j["plans"] = r.plans;
  j["rejected_replans"] = r.rejected_replans;
  j["plan_us"] = {{"max", r.max_plan_us}, {"last", r.last_plan_us}};
  j["mpc_solve_us"] = {{"median", r.mpc_solve_us.median},
                       {"p99", r.mpc_solve_us.p99},
                       {"max", r.mpc_solve_us.max},
                       {"solves", r.mpc_solve_us.count}};
  j["realtime_factor"] = r.realtime_factor;
  return j;
}

const std::vector<std::string>& robot_episode_csv_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> c = episode_csv_columns();
    for (const char* name : {"approach", "estimator", "kick_phase", "fell", "stood_after",
                             "peak_tilt_after_deg", "velocity_disturbance", "settle_time",
                             "max_heading_change_deg", "single_support", "planned_swing_time",
                             "impact_point_error", "impact_speed_error", "plans"}) {
      c.push_back(name);
    }
    return c;
  }();
  return columns;
}

std::string robot_episode_csv_row(double angle_deg, const sim::RobotKickResult& r) {
  auto num = [](double x) { return std::isfinite(x) ? format_number(x) : std::string(); };
  std::string row = episode_csv_row(angle_deg, r.shot);
  const std::string fields[] = {
      std::string(sim::to_string(r.approach)),
      std::string(control::to_string(r.estimator)),
      r.kick_phase,
      r.fell ? "1" : "0",
      r.stood_after ? "1" : "0",
      num(r.peak_tilt_after / kDegree),
      num(r.velocity_disturbance),
      num(r.settle_time),
      num(r.max_heading_change / kDegree),
      num(r.single_support),
      num(r.planned_swing_time),
      num(r.impact_point_error),
      num(r.impact_speed_error),
      std::to_string(r.plans),
  };
  for (const auto& f : fields) row += "," + f;
  return row;
}

}  // namespace stoft::reports
