#pragma once
// A robot kick's per-tick log (the `stoft sim --scenario kick --log` columns) read back by
// column, for the kick report (kick_report.cpp) and the paper report (paper_robot.cpp).
// Internal header.

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace stoft::reports {

// The numeric columns by name, NaN for an empty field; kick_phase as text.
struct KickLogTable {
  std::map<std::string, std::vector<double>> column;
  std::vector<std::string> phase;
  std::size_t rows() const { return phase.size(); }
  // The column, empty when the log has none of that name.
  const std::vector<double>& at(const std::string& name) const {
    static const std::vector<double> none;
    const auto it = column.find(name);
    return it == column.end() ? none : it->second;
  }
};

inline KickLogTable parse_kick_log_table(const std::string& text) {
  KickLogTable log;
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> names;
  if (std::getline(in, line)) {
    std::stringstream header(line);
    for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  }
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string cell;
    for (std::size_t i = 0; i < names.size() && std::getline(row, cell, ','); ++i) {
      if (names[i] == "kick_phase") {
        log.phase.push_back(cell);
      } else {
        log.column[names[i]].push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
      }
    }
  }
  return log;
}

}  // namespace stoft::reports
