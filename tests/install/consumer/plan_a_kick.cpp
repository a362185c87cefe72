// Plans the default toe kick with the installed library and checks what the plan promises: ok()
// status, the kick point reached at the asked velocity, the speed limit held. With an asset
// root as its argument it also loads the installed robot description.
#include <cstdio>
#include <string>

#include <stoft/model/assets.h>
#include <stoft/model/description.h>
#include <stoft/planners/stoft.h>

int main(int argc, char** argv) {
  const stoft::planners::SwingSpec spec = stoft::planners::default_kick_spec();
  const stoft::planners::SwingPlan plan = stoft::planners::plan_swing(spec);
  if (!plan.ok()) {
    std::printf("plan not ok: %s\n", plan.reason.c_str());
    return 1;
  }
  const stoft::planners::TrajectoryPoint at = plan.trajectory.at(plan.impact_time);
  const double miss = (at.p - spec.via).norm(), speed_miss = (at.v - spec.via_velocity).norm();
  std::printf("status %s, impact at %.3f s, miss %.2e m, %.2e m/s, max speed %.3f of %.3f\n",
              std::string(stoft::planners::to_string(plan.status)).c_str(), plan.impact_time, miss, speed_miss,
              plan.check.max_speed, spec.limits.v_max);
  if (miss > 1e-6 || speed_miss > 1e-6 || plan.check.max_speed > spec.limits.v_max * 1.001) return 1;
  if (argc > 1) {
    stoft::model::set_asset_root(argv[1]);
    std::string why;
    const auto robot = stoft::model::RobotDescription::load_file(stoft::model::default_urdf_path(), &why);
    if (!robot) {
      std::printf("robot description: %s\n", why.c_str());
      return 1;
    }
    std::printf("robot %s from %s\n", robot->name().c_str(), stoft::model::default_urdf_path().c_str());
  }
  return 0;
}
