// Kick logs and the Ceres calibration: the fit recovers the parameters that generated the logs
// and its uncertainty is honest; malformed logs are refused naming the line and field; the
// generator is deterministic and the committed dataset is what it writes.

#include "stoft/planners/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "stoft/planners/kick_log.h"

#ifndef STOFT_SOURCE_DIR
#define STOFT_SOURCE_DIR "."
#endif

namespace stoft::planners {
namespace {

std::vector<KickLog> generate(const SyntheticKickOptions& options) {
  std::vector<KickLog> logs;
  std::string why;
  EXPECT_TRUE(synthetic_kick_logs(options, &logs, &why)) << why;
  return logs;
}

std::string csv_of(const SyntheticKickOptions& options) { return kick_logs_csv(generate(options)); }

std::vector<KickLog> parsed(const std::string& csv) {
  std::vector<KickLog> logs;
  std::string why;
  EXPECT_TRUE(parse_kick_logs(csv, &logs, &why)) << why;
  return logs;
}

TEST(Calibration, RecoversTheGeneratingParameters) {
  struct Truth {
    double alpha, rolling;
  };
  for (const Truth truth : {Truth{0.65, 0.25}, Truth{0.4, 0.5}, Truth{0.85, 0.1}}) {
    SyntheticKickOptions o;
    o.restitution = truth.alpha;
    o.rolling_deceleration = truth.rolling;
    // Through the CSV, as `stoft calibrate` reads it.
    const Calibration fit = calibrate_ball(parsed(csv_of(o)));
    ASSERT_TRUE(fit.ok) << fit.message;
    EXPECT_NEAR(fit.restitution, truth.alpha, 0.02);
    EXPECT_NEAR(fit.rolling_deceleration, truth.rolling, 0.1 * truth.rolling);
    EXPECT_TRUE(std::isfinite(fit.restitution_std) && fit.restitution_std > 0.0);
    EXPECT_TRUE(std::isfinite(fit.rolling_std) && fit.rolling_std > 0.0);
    // The errors are of the size the uncertainty claims.
    EXPECT_LT(std::abs(fit.restitution - truth.alpha), 4.0 * fit.restitution_std);
    EXPECT_LT(std::abs(fit.rolling_deceleration - truth.rolling), 4.0 * fit.rolling_std);
    EXPECT_EQ(fit.kicks, o.kicks);
    EXPECT_EQ(fit.rolling_kicks, o.kicks);
    EXPECT_EQ(fit.samples, o.kicks * 31);
    // The residuals are the measurement noise (velocity residuals combine three noisy terms).
    EXPECT_NEAR(fit.rolling_rms, o.noise, 0.3 * o.noise);
    EXPECT_GT(fit.impact_rms, o.noise);
    EXPECT_LT(fit.impact_rms, 3.0 * o.noise);
    EXPECT_GT(fit.final_cost, 0.0);
  }
}

TEST(Calibration, UncertaintyMatchesTheSpreadOverSeeds) {
  // Standardized errors over independent data sets: their RMS is about 1 when the reported
  // standard deviations are right (within a factor 2 for 12 draws).
  double alpha_z2 = 0.0, rolling_z2 = 0.0;
  const int seeds = 12;
  for (int seed = 1; seed <= seeds; ++seed) {
    SyntheticKickOptions o;
    o.seed = static_cast<std::uint64_t>(seed) * 1000;
    o.kicks = 20;
    const Calibration fit = calibrate_ball(generate(o));
    ASSERT_TRUE(fit.ok) << fit.message;
    alpha_z2 += std::pow((fit.restitution - o.restitution) / fit.restitution_std, 2);
    rolling_z2 +=
        std::pow((fit.rolling_deceleration - o.rolling_deceleration) / fit.rolling_std, 2);
  }
  EXPECT_GT(std::sqrt(alpha_z2 / seeds), 0.5);
  EXPECT_LT(std::sqrt(alpha_z2 / seeds), 2.0);
  EXPECT_GT(std::sqrt(rolling_z2 / seeds), 0.5);
  EXPECT_LT(std::sqrt(rolling_z2 / seeds), 2.0);
}

TEST(Calibration, NoiseFreeLogsFitExactlyAndFixedLaunchWorks) {
  SyntheticKickOptions o;
  o.noise = 0.0;
  o.restitution = 0.7;
  o.rolling_deceleration = 0.3;
  const std::vector<KickLog> logs = generate(o);
  const Calibration fit = calibrate_ball(logs);
  ASSERT_TRUE(fit.ok) << fit.message;
  // Only the CSV's 1e-6 rounding remains.
  EXPECT_NEAR(fit.restitution, 0.7, 1e-5);
  EXPECT_NEAR(fit.rolling_deceleration, 0.3, 1e-4);
  EXPECT_LT(fit.residual_rms, 1e-5);

  CalibrationOptions fixed;
  fixed.fit_launch = false;
  const Calibration held = calibrate_ball(logs, fixed);
  ASSERT_TRUE(held.ok) << held.message;
  EXPECT_NEAR(held.rolling_deceleration, 0.3, 1e-4);
}

TEST(Calibration, RefusesWhatItCannotFit) {
  EXPECT_FALSE(calibrate_ball({}).ok);
  KickLog short_track;
  short_track.foot_velocity = Eigen::Vector3d(2, 0, 0);
  short_track.ball_velocity_out = Eigen::Vector3d(3.3, 0, 0);
  short_track.track = {{0.0, Eigen::Vector2d(0, 0)}, {0.1, Eigen::Vector2d(0.33, 0)}};
  const Calibration fit = calibrate_ball({short_track, short_track});
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.message.find("no kick has a rolling track"), std::string::npos) << fit.message;
  CalibrationOptions bad;
  bad.min_track_samples = 1;
  const Calibration invalid = calibrate_ball(generate({}), bad);
  EXPECT_FALSE(invalid.ok);
  EXPECT_NE(invalid.message.find("min_track_samples"), std::string::npos) << invalid.message;
}

// A small valid log: two kicks of three samples each.
std::string small_log() {
  SyntheticKickOptions o;
  o.kicks = 2;
  o.track_duration = 0.2;
  return csv_of(o);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string text_of(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string refusal(const std::string& csv) {
  std::vector<KickLog> logs;
  std::string why;
  EXPECT_FALSE(parse_kick_logs(csv, &logs, &why)) << csv;
  return why;
}

// Replaces field `column` of line `line` (0-based) with `value`.
std::string with_field(std::vector<std::string> lines, std::size_t line, std::size_t column,
                       const std::string& value) {
  std::vector<std::string> fields;
  std::stringstream in(lines[line]);
  for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
  fields[column] = value;
  std::string joined;
  for (const auto& f : fields) {
    if (!joined.empty()) joined += ',';
    joined += f;
  }
  lines[line] = joined;
  return text_of(lines);
}

TEST(KickLogCsv, MalformedLogsAreRefusedNamingLineAndField) {
  const std::vector<std::string> lines = lines_of(small_log());
  ASSERT_EQ(lines.size(), 7u);
  ASSERT_EQ(parsed(text_of(lines)).size(), 2u);

  EXPECT_EQ(refusal(with_field(lines, 3, 2, "abc")),
            "line 4: foot_vx: expected a finite number, got 'abc'");
  EXPECT_EQ(refusal(with_field(lines, 2, 12, "nan")),
            "line 3: ball_y: expected a finite number, got 'nan'");
  EXPECT_EQ(refusal(with_field(lines, 5, 0, "1.5")),
            "line 6: kick_id: expected an integer, got '1.5'");

  std::vector<std::string> short_row = lines;
  short_row[4] = short_row[4].substr(0, short_row[4].rfind(','));
  EXPECT_EQ(refusal(text_of(short_row)), "line 5: ball_y: missing (12 of 13 fields)");
  std::vector<std::string> long_row = lines;
  long_row[6] += ",1.0";
  EXPECT_EQ(refusal(text_of(long_row)), "line 7: 14 fields, the header has 13");

  std::vector<std::string> no_column = lines;
  no_column[0] = no_column[0].substr(0, no_column[0].rfind(','));
  EXPECT_EQ(refusal(text_of(no_column)).rfind("line 1: missing column 'ball_y'", 0), 0u);
  EXPECT_EQ(refusal(with_field(lines, 0, 3, "foot_speed"))
                .rfind("line 1: unknown column 'foot_speed'", 0),
            0u);
  EXPECT_EQ(refusal(with_field(lines, 0, 3, "foot_vx")), "line 1: column 'foot_vx' appears twice");
  EXPECT_EQ(refusal("").rfind("line 1: missing header", 0), 0u);

  EXPECT_EQ(refusal(with_field(lines, 2, 3, "9.5"))
                .rfind("line 3: foot_vy: differs from the kick's first row (line 2)", 0),
            0u);
  EXPECT_EQ(refusal(with_field(lines, 3, 1, "0.050")),
            "line 4: t: 0.050 is not after the kick's previous sample (line 3)");
  EXPECT_EQ(refusal(with_field(lines, 1, 1, "-0.1")),
            "line 2: t: must be >= 0 (s since the impact), got -0.1");
  // Kick 1 again after kick 2.
  std::vector<std::string> split = lines;
  split.push_back(lines[1]);
  EXPECT_EQ(
      refusal(text_of(split)).rfind("line 8: kick_id: kick 1 (begun on line 2) appears again", 0),
      0u);
}

TEST(KickLogCsv, ColumnsInAnyOrderCrlfAndRoundTrip) {
  const std::vector<KickLog> logs = generate({});
  const std::string csv = kick_logs_csv(logs);
  const std::vector<KickLog> back = parsed(csv);
  ASSERT_EQ(back.size(), logs.size());
  for (std::size_t k = 0; k < logs.size(); ++k) {
    EXPECT_EQ(back[k].kick_id, logs[k].kick_id);
    EXPECT_EQ(back[k].foot_velocity, logs[k].foot_velocity);
    EXPECT_EQ(back[k].ball_velocity_in, logs[k].ball_velocity_in);
    EXPECT_EQ(back[k].ball_velocity_out, logs[k].ball_velocity_out);
    ASSERT_EQ(back[k].track.size(), logs[k].track.size());
    for (std::size_t j = 0; j < logs[k].track.size(); ++j) {
      EXPECT_EQ(back[k].track[j].t, logs[k].track[j].t);
      EXPECT_EQ(back[k].track[j].p, logs[k].track[j].p);
    }
  }
  EXPECT_EQ(kick_logs_csv(back), csv);

  // ball_y and kick_id swapped, CRLF line ends, a blank line: the same kicks.
  std::string swapped;
  for (std::string line : lines_of(small_log())) {
    const std::size_t first = line.find(','), last = line.rfind(',');
    swapped += line.substr(last + 1) + line.substr(first, last - first + 1) +
               line.substr(0, first) + "\r\n";
  }
  swapped += "\r\n";
  EXPECT_EQ(kick_logs_csv(parsed(swapped)), small_log());
}

TEST(KickLogGenerator, DeterministicAndValidated) {
  SyntheticKickOptions o;
  o.seed = 42;
  EXPECT_EQ(csv_of(o), csv_of(o));
  SyntheticKickOptions other = o;
  other.seed = 43;
  EXPECT_NE(csv_of(o), csv_of(other));
  // The first row of seed 42, pinned, so that a change of the draws shows here and not only
  // in the golden file.
  const std::vector<std::string> lines = lines_of(csv_of(o));
  ASSERT_EQ(lines.size(), 1u + 40u * 31u);
  EXPECT_EQ(lines[1],
            "1,0.000,2.487598,1.157512,-0.003122,-0.512649,-0.532873,-0.031749,4.460695,2.319187,"
            "0.017025,0.228068,0.057463");

  std::vector<KickLog> logs;
  std::string why;
  SyntheticKickOptions bad;
  bad.noise = -1.0;
  EXPECT_FALSE(synthetic_kick_logs(bad, &logs, &why));
  EXPECT_EQ(why.rfind("noise:", 0), 0u) << why;
  bad = SyntheticKickOptions{};
  bad.kicks = 0;
  EXPECT_FALSE(synthetic_kick_logs(bad, &logs, &why));
  EXPECT_EQ(why.rfind("kicks:", 0), 0u) << why;
  bad = SyntheticKickOptions{};
  bad.restitution = 1.5;
  EXPECT_FALSE(synthetic_kick_logs(bad, &logs, &why));
  EXPECT_EQ(why.rfind("restitution:", 0), 0u) << why;
}

// datasets/kick-logs-synthetic.csv is what
//   stoft calibrate --generate datasets/kick-logs-synthetic.csv --seed 1 --alpha 0.65
//                   --rolling 0.25 --noise 0.02
// writes (datasets/README.md). When the generator changes on purpose, regenerate it.
TEST(KickLogGenerator, CommittedFileIsWhatTheGeneratorWrites) {
  const std::string path = std::string(STOFT_SOURCE_DIR) + "/datasets/kick-logs-synthetic.csv";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << "cannot read " << path;
  std::ostringstream committed;
  committed << in.rdbuf();
  SyntheticKickOptions o;
  o.seed = 1;
  o.restitution = 0.65;
  o.rolling_deceleration = 0.25;
  o.noise = 0.02;
  EXPECT_TRUE(committed.str() == csv_of(o)) << path << " differs from the generator's output";
}

}  // namespace
}  // namespace stoft::planners
