// Schema table of the kick scenarios' perception (sim::PerceptionConfig): where the ball and
// the goal come from, the camera's image effects, and the detector thresholds a user
// would tune (the camera itself is the model's only one, `head`; stoft perceive --camera names
// it). Names follow PerceptionConfig::validate's (effects.*, ball_detector.*,
// goal_detector.*), so a refusal names the dotted key. Mounted under perception.*.

#include "stoft/config/tables.h"

namespace stoft::config {

using namespace stoft::sim;

const Table<perception::ImageEffects>& image_effects_table() {
  static const Table<perception::ImageEffects> t = [] {
    Table<perception::ImageEffects> t;
    using E = perception::ImageEffects;
    t.number("blur_sigma", &E::blur_sigma, "px", 0.0, 10.0, "lens blur (Gaussian sigma)");
    t.number("noise_sigma", &E::noise_sigma, "levels", 0.0, 64.0, "sensor noise (normal, per channel)");
    t.number("motion_blur_px", &E::motion_blur_px, "px", 0.0, 50.0, "motion blur length (0: none)");
    t.number("motion_blur_angle", &E::motion_blur_angle, "rad", -3.2, 3.2,
             "motion blur direction in the image (0: along u)");
    t.check([](const E& e, std::string* why) { return e.validate(why); });
    return t;
  }();
  return t;
}

const Table<perception::BallDetectorOptions>& ball_detector_table() {
  static const Table<perception::BallDetectorOptions> t = [] {
    Table<perception::BallDetectorOptions> t;
    using B = perception::BallDetectorOptions;
    t.number("max_saturation", &B::max_saturation, "", 0.0, 1.0,
             "white mask: pixels at most this saturated", true, true);
    t.integer("min_value", &B::min_value, "levels", 0, 255, "candidate mask: pixels at least this bright");
    t.integer("white_min_value", &B::white_min_value, "levels", 0, 255,
              "opaque-white mask (goal detector, thickness check): pixels at least this bright");
    t.number("strict_saturation", &B::strict_saturation, "", 0.0, 1.0,
             "the strict pass through a net: pixels at most this saturated", true);
    t.integer("open_px", &B::open_px, "px", 0, 31, "opening that cuts thin parts (lines, posts) off a region");
    t.number("min_radius_px", &B::min_radius_px, "px", 1.0, 1000.0, "smallest apparent ball radius");
    t.number("max_radius_px", &B::max_radius_px, "px", 1.0, 5000.0, "largest apparent ball radius");
    t.number("max_range", &B::max_range, "m", 0.0, 100.0, "a ball farther than this is not reported", true);
    t.integer("ransac_iterations", &B::ransac_iterations, "", 1, 10000, "cone fits per candidate");
    t.number("inlier_px", &B::inlier_px, "px", 0.0, 20.0, "boundary point to fitted cone", true);
    t.number("min_confidence", &B::min_confidence, "", 0.0, 1.0, "a whole region's candidate needs this");
    t.number("min_part_confidence", &B::min_part_confidence, "", 0.0, 1.0,
             "a candidate opened out of a region or found by the strict pass needs this");
    t.number("outlined_part_coverage", &B::outlined_part_coverage, "", 0.0, 1.0,
             "a part covering this much of its circle, its size agreeing, needs min_outlined_part_confidence");
    t.number("min_outlined_part_confidence", &B::min_outlined_part_confidence, "", 0.0, 1.0,
             "that part's confidence bound (a ball through the net or beside a post)");
    t.number("min_thickness", &B::min_thickness, "", 0.0, 1.0,
             "a candidate's opaque-white disc over its radius (pieces of a post or bar are thinner)");
    t.number("min_part_thickness", &B::min_part_thickness, "", 0.0, 1.0,
             "the same for parts opened out of a region and regions of the strict pass");
    t.number("range_agreement", &B::range_agreement, "", 0.0, 10.0,
             "relative disagreement of the ground and size cues still fused", true);
    t.check([](const B& b, std::string* why) { return b.validate(why); });
    return t;
  }();
  return t;
}

const Table<perception::GoalDetectorOptions>& goal_detector_table() {
  static const Table<perception::GoalDetectorOptions> t = [] {
    Table<perception::GoalDetectorOptions> t;
    using G = perception::GoalDetectorOptions;
    t.number("post_radius", &G::post_radius, "m", 0.0, 1.0, "the goal's post radius", true);
    t.number("expected_width", &G::expected_width, "m", 0.0, 20.0, "the goal mouth's width", true);
    t.number("width_tolerance", &G::width_tolerance, "", 0.0, 1.0,
             "accepted relative error of the measured width", true);
    t.integer("min_height_px", &G::min_height_px, "px", 1, 10000, "a goal's posts at least this tall");
    t.check([](const G& g, std::string* why) { return g.validate(why); });
    return t;
  }();
  return t;
}

const Table<PerceptionConfig>& perception_table() {
  static const Table<PerceptionConfig> t = [] {
    Table<PerceptionConfig> t;
    t.choice<Perception>(
        "mode", &PerceptionConfig::mode, {"truth", "camera"},
        [](Perception p) { return std::string(to_string(p)); },
        [](const std::string& s) { return *perception_from_string(s); },
        "truth: the kick is planned from the nominal ball and goal; camera: from the head camera's");
    t.mount("effects", &PerceptionConfig::effects, image_effects_table());
    t.mount("ball_detector", &PerceptionConfig::ball, ball_detector_table());
    t.mount("goal_detector", &PerceptionConfig::goal, goal_detector_table());
    return t;
  }();
  return t;
}

}  // namespace stoft::config
