#include "stoft/reports/goal_evaluation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "stoft/reports/bench.h"
#include "stoft/reports/number_text.h"

namespace stoft::reports {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Nearest-rank percentile (p in (0, 100]); NaN (null in JSON) for an empty set.
double pct(const std::vector<double>& v, double p) { return v.empty() ? std::nan("") : percentile(v, p); }

// The goal line's left direction as the camera sees it (horizontal, unit).
Eigen::Vector2d left_of(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, const Eigen::Vector3d& eye) {
  Eigen::Vector2d along(-normal.y(), normal.x());
  const Eigen::Vector2d view = (centre - eye).head<2>();
  if (view.x() * along.y() - view.y() * along.x() < 0.0) along = -along;  // left: counter-clockwise of the view
  return along.normalized();
}

nlohmann::ordered_json stats(const std::vector<double>& v) {
  return {{"frames", v.size()}, {"median", pct(v, 50.0)}, {"p90", pct(v, 90.0)}};
}

std::string figure(const std::vector<double>& v, double scale, const std::string& unit) {
  if (v.empty()) return "none";
  return fixed(scale * pct(v, 50.0), 1) + " " + unit + " median, " + fixed(scale * pct(v, 90.0), 1) + " " + unit +
         " p90 over " + std::to_string(v.size());
}

}  // namespace

void GoalTally::count(const std::string& file, const sim::FrameTruth& t, const perception::PinholeCamera& camera,
                      const perception::GoalDetection& goal, const perception::GoalDetectorOptions& options) {
  if (!t.goal_in_scene) {
    ++without;
    if (goal.found) {
      ++false_goals;
      misses.push_back(file + ": false goal");
    }
    return;
  }
  const double view = perception::goal_frame_in_view(camera, t.goal.centre, t.goal.normal, options);
  const double error = (goal.centre - t.goal.centre).head<2>().norm();
  const bool match = goal.found && error < kGoalMatchRadius;
  if (view < kGoalHalfInView) {
    ++partly;
    partly_found += match;
    partly_wrong += goal.found && !match;
    return;
  }
  ++in_view;
  const Eigen::Vector3d eye = camera.position();
  if (t.goal.normal.head<2>().dot((eye - t.goal.centre).head<2>()) < 0.0) ++seen_from_behind;
  const std::string where = " (in view " + fixed(view, 2) + ", " + t.occluder + ")";
  if (!match) {
    wrong_place += goal.found;
    misses.push_back(file + (goal.found ? ": goal in the wrong place, " + fixed(error, 2) + " m" : ": goal missed") +
                     where);
    return;
  }
  ++found;
  if (goal.posts == 1) one_post.push_back(file);
  centre_errors.push_back(error);
  const Eigen::Vector2d true_left = left_of(t.goal.centre, t.goal.normal, eye);
  const Eigen::Vector2d seen_left = left_of(goal.centre, goal.normal, eye);
  heading_errors_deg.push_back(std::acos(std::clamp(std::abs(true_left.dot(seen_left)), 0.0, 1.0)) * 180.0 / kPi);
  aim_centre_errors.push_back(error);
  ((t.goal.centre - eye).head<2>().norm() <= 3.0 ? near_aim_errors : far_aim_errors).push_back(error);
  const double corner = 0.5 * options.expected_width - kGoalCornerInset;
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d truth = t.goal.centre.head<2>() + side * corner * true_left;
    const Eigen::Vector2d seen = goal.centre.head<2>() + side * corner * seen_left;
    aim_corner_errors.push_back((seen - truth).norm());
  }
}

nlohmann::ordered_json GoalTally::json() const {
  nlohmann::ordered_json j;
  j["half_in_view_frames"] = in_view;
  j["found_half_in_view"] = found;
  j["recall_half_in_view"] = in_view ? static_cast<double>(found) / in_view : 0.0;
  j["wrong_place_half_in_view"] = wrong_place;
  j["found_from_one_post"] = one_post.size();
  j["one_post_frames"] = one_post;
  j["seen_from_behind"] = seen_from_behind;
  j["less_than_half_in_view_frames"] = partly;
  j["less_than_half_in_view_found"] = partly_found;
  j["less_than_half_in_view_wrong_place"] = partly_wrong;
  j["frames_without_goal"] = without;
  j["false_goals_without_goal"] = false_goals;
  j["centre_error_m"] = stats(centre_errors);
  j["heading_error_deg"] = stats(heading_errors_deg);
  j["aim_centre_error_m"] = stats(aim_centre_errors);
  j["aim_centre_error_m_within_3m"] = stats(near_aim_errors);
  j["aim_centre_error_m_beyond_3m"] = stats(far_aim_errors);
  j["aim_corner_error_m"] = stats(aim_corner_errors);
  j["misses"] = misses;
  return j;
}

std::string GoalTally::text() const {
  std::ostringstream s;
  s << "goal recall (>= half in view): " << found << "/" << in_view << " (" << one_post.size() << " from one post, "
    << wrong_place << " in the wrong place, " << seen_from_behind << " seen from behind)\n"
    << "goal false detections without a goal: " << false_goals << "/" << without << "\n"
    << "goal less than half in view: found " << partly_found << "/" << partly << ", wrong place " << partly_wrong
    << "\n"
    << "goal centre error: " << figure(centre_errors, 1000.0, "mm") << "\n"
    << "goal heading error: " << figure(heading_errors_deg, 1.0, "deg") << "\n"
    << "aim-point error, mouth centre: " << figure(aim_centre_errors, 1000.0, "mm") << " (within 3 m: "
    << figure(near_aim_errors, 1000.0, "mm") << "; beyond: " << figure(far_aim_errors, 1000.0, "mm") << ")\n"
    << "aim-point error, " << fixed(kGoalCornerInset, 2) << " m inside a post: "
    << figure(aim_corner_errors, 1000.0, "mm") << "\n";
  for (const auto& m : misses) s << "  " << m << '\n';
  return s.str();
}

}  // namespace stoft::reports
