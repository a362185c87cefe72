#pragma once
// What the accuracy sweep's files (sweep_report.cpp) and the grid sweep's (grid_sweep.cpp)
// share: the impact figures' spread, the planners' labels, and reading the shards' directories
// that `stoft merge` joins. Internal header.

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stoft/reports/sweep_report.h"

namespace stoft::reports::sweep_files {

using Json = nlohmann::ordered_json;

// Median and largest of a sample (NaN for an empty one).
struct Spread {
  int n = 0;
  double median = std::nan("");
  double max = std::nan("");
};
Spread spread(std::vector<double> values);
// {"n", "median", "max"}, null for a NaN.
Json spread_json(const Spread& s);

// The report's name of a planner.
std::string planner_label(const std::string& planner);

// run.json's record of how the files were made: commands, wall time and threads.
Json run_record(const SweepRun& run);

// trials.csv's text: the header, then one line per row (fields joined by commas).
std::string csv_text(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows);

// Column access by name on trials.csv rows.
class Columns {
 public:
  explicit Columns(const std::vector<std::string>& header);
  const std::string& text(const std::vector<std::string>& row, const std::string& column) const;
  // NaN when the field is empty (or not a number).
  double number(const std::vector<std::string>& row, const std::string& column) const;

 private:
  std::map<std::string, std::size_t> index_;
};

// The whole file; false with "cannot read '<path>'" in *why (when given).
bool read_text(const std::filesystem::path& path, std::string* text, std::string* why);

// The shards of one sweep as `stoft merge` reads them: their common summary.json "config",
// their trials.csv rows by episode index, and *run summed from their run.json files.
struct Shards {
  Json config;
  std::map<int, std::vector<std::string>> rows;
};
// How a sweep's kind reads its summary.json: `check` refuses a summary that is not of this kind
// (why, without the path); `header` gives the trials.csv header the first shard's config asks
// for (false with why). `keep_run_config`: take run.json's "config" into run->config.
struct ShardFormat {
  std::function<bool(const Json& summary, std::string* why)> check;
  std::function<bool(const Json& config, std::vector<std::string>* header, std::string* why)> header;
  bool keep_run_config = false;
};
// Reads every directory: the configurations must agree, the shards be one set of N with each
// index once, every row well formed and every episode index once. *why names the file and line.
bool read_shards(const std::vector<std::string>& dirs, const ShardFormat& format, Shards* shards,
                 SweepRun* run, std::string* why);

}  // namespace stoft::reports::sweep_files
