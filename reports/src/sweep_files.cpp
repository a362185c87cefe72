#include "sweep_files.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "stoft/config/grid.h"
#include "stoft/model/fail.h"
#include "stoft/reports/number_text.h"

namespace stoft::reports::sweep_files {
namespace {

// One shard's run.json into *run (commands, wall time, jobs); a missing or odd one is skipped,
// as it only records how the shard was made.
void add_run(const std::filesystem::path& dir, bool keep_config, SweepRun* run) {
  std::string text;
  if (!read_text(dir / "run.json", &text, nullptr)) return;
  try {
    const Json r = Json::parse(text);
    for (const auto& command : r.at("commands")) run->commands.push_back(command.get<std::string>());
    run->wall_time_s += r.at("wall_time_s").get<double>();
    run->jobs = std::max(run->jobs, r.at("jobs").get<int>());
    if (keep_config && run->config.is_null() && r.contains("config")) run->config = r.at("config");
  } catch (const nlohmann::json::exception&) {
  }
}

// One shard's trials.csv rows into *rows, the header checked.
bool add_rows(const std::filesystem::path& dir, const std::vector<std::string>& header,
              std::map<int, std::vector<std::string>>* rows, std::string* why) {
  std::string text;
  if (!read_text(dir / "trials.csv", &text, why)) return false;
  const std::string path = (dir / "trials.csv").string();
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    const auto fields = config::split(line, ',');
    if (line_number == 1) {
      if (fields != header) return fail(why, path + ": unexpected header");
      continue;
    }
    if (line.empty()) continue;
    double index_value = 0;
    if (fields.size() != header.size() || !parse_number(fields[0], &index_value)) {
      return fail(why, path + ":" + std::to_string(line_number) + ": malformed row");
    }
    if (!rows->emplace(static_cast<int>(index_value), fields).second) {
      return fail(why, path + ":" + std::to_string(line_number) + ": episode " + fields[0] +
                           " appears twice");
    }
  }
  return true;
}

}  // namespace

Spread spread(std::vector<double> values) {
  Spread s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  s.median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  s.max = values.back();
  return s;
}

Json spread_json(const Spread& s) {
  Json j;
  j["n"] = s.n;
  j["median"] = std::isfinite(s.median) ? Json(s.median) : Json(nullptr);
  j["max"] = std::isfinite(s.max) ? Json(s.max) : Json(nullptr);
  return j;
}

std::string planner_label(const std::string& planner) {
  return planner == "stoft" ? "STOFT" : planner == "baseline" ? "baseline (straight kick)" : planner;
}

Json run_record(const SweepRun& run) {
  Json j;
  j["commands"] = run.commands;
  j["wall_time_s"] = run.wall_time_s;
  j["jobs"] = run.jobs;
  return j;
}

std::string csv_text(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (const auto& c : header) out += (out.empty() ? "" : ",") + c;
  out += '\n';
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) line += (i ? "," : "") + row[i];
    out += line + '\n';
  }
  return out;
}

Columns::Columns(const std::vector<std::string>& header) {
  for (std::size_t i = 0; i < header.size(); ++i) index_[header[i]] = i;
}

const std::string& Columns::text(const std::vector<std::string>& row, const std::string& column) const {
  return row[index_.at(column)];
}

double Columns::number(const std::vector<std::string>& row, const std::string& column) const {
  double x = std::nan("");
  if (!parse_number(text(row, column), &x)) return std::nan("");
  return x;
}

bool read_text(const std::filesystem::path& path, std::string* text, std::string* why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(why, "cannot read '" + path.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

bool read_shards(const std::vector<std::string>& dirs, const ShardFormat& format, Shards* shards,
                 SweepRun* run, std::string* why) {
  if (dirs.empty()) return fail(why, "no sweep directories to merge");
  bool first = true;
  std::optional<int> shard_count;
  std::set<int> shards_seen;
  std::vector<std::string> header;
  shards->rows.clear();
  run->commands.clear();
  run->wall_time_s = 0.0;
  run->jobs = 1;
  for (const auto& dir : dirs) {
    const std::filesystem::path d(dir);
    const std::string summary_path = (d / "summary.json").string();
    std::string text;
    if (!read_text(d / "summary.json", &text, why)) return false;
    Json summary;
    try {
      summary = Json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      return fail(why, summary_path + ": " + e.what());
    }
    std::string reason;
    if (!format.check(summary, &reason)) return fail(why, summary_path + ": " + reason);
    if (first) {
      first = false;
      shards->config = summary.at("config");
      if (!format.header(shards->config, &header, &reason)) {
        return fail(why, summary_path + ": config: " + reason);
      }
    } else if (shards->config != summary.at("config")) {
      return fail(why, dir + ": its sweep configuration differs from " + dirs.front() + "'s");
    }
    const int count = summary.contains("shard") ? summary["shard"].value("count", 1) : 1;
    const int index = summary.contains("shard") ? summary["shard"].value("index", 1) : 1;
    if (shard_count && *shard_count != count) {
      return fail(why, dir + ": shard of " + std::to_string(count) + ", the others of " +
                           std::to_string(*shard_count));
    }
    shard_count = count;
    if (!shards_seen.insert(index).second) {
      return fail(why, dir + ": shard " + std::to_string(index) + " given twice");
    }
    add_run(d, format.keep_run_config, run);
    if (!add_rows(d, header, &shards->rows, why)) return false;
  }
  if (static_cast<int>(shards_seen.size()) != *shard_count) {
    std::string missing;
    for (int i = 1; i <= *shard_count; ++i) {
      if (!shards_seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    }
    return fail(why, "shards missing: " + missing + " of " + std::to_string(*shard_count));
  }
  return true;
}

}  // namespace stoft::reports::sweep_files
