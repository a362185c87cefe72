#include "stoft/config/grid.h"

#include <charconv>
#include <cmath>

#include "stoft/sim/random.h"
#include "stoft/model/fail.h"

namespace stoft::config {
namespace {

bool strict_double(const std::string& text, double* x) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *x);
  return ec == std::errc() && ptr == end && std::isfinite(*x);
}

}  // namespace

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = text.find(sep, begin);
    out.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return out;
    begin = end + 1;
  }
}

bool parse_axis(const std::string& text, GridAxis* axis, std::string* why) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return fail(why, "--grid: expected KEY=V1,V2,... or KEY=START:STOP:STEP, got '" + text + "'");
  }
  axis->key = text.substr(0, eq);
  axis->values.clear();
  const std::string body = text.substr(eq + 1);
  const Key<RunConfig>* key = run_schema().find(axis->key);
  if (key == nullptr || !sweepable(axis->key)) {
    return fail(why, "--grid " + axis->key + ": not a key a grid can sweep (see `stoft config schema`)");
  }
  const KeyInfo& info = key->info;
  const std::string where = "--grid " + axis->key + ": ";
  const auto range = split(body, ':');
  if (range.size() == 3 && (info.kind == Kind::number || info.kind == Kind::integer)) {
    double a = 0, b = 0, step = 0;
    if (!strict_double(range[0], &a) || !strict_double(range[1], &b) || !strict_double(range[2], &step)) {
      return fail(why, where + "expected START:STOP:STEP numbers, got '" + body + "'");
    }
    if (!(step > 0.0) || b < a) return fail(why, where + "STEP must be > 0 and STOP >= START, got '" + body + "'");
    const double count = std::floor((b - a) / step + 1e-9) + 1.0;
    if (count > kMaxAxisValues) {
      return fail(why, where + "more than " + std::to_string(kMaxAxisValues) + " values in '" + body + "'");
    }
    for (int k = 0; k < static_cast<int>(count); ++k) {
      // Rounded to 1e-9 so that 0:1:0.1 gives 0.3, not 0.30000000000000004.
      const double x = std::round((a + k * step) * 1e9) / 1e9;
      if (info.kind == Kind::integer) {
        if (x != std::floor(x)) return fail(why, where + "expected integers, '" + body + "' gives " + value_text(Json(x)));
        axis->values.emplace_back(static_cast<long long>(x));
      } else {
        axis->values.emplace_back(x);
      }
    }
  } else if (range.size() == 1) {
    const auto parts = split(body, info.kind == Kind::vector3 ? ';' : ',');
    if (parts.size() > static_cast<std::size_t>(kMaxAxisValues)) {
      return fail(why, where + "more than " + std::to_string(kMaxAxisValues) + " values");
    }
    for (const auto& part : parts) {
      Json v;
      std::string reason;
      if (!parse_text(info, part, &v, &reason)) return fail(why, where + reason);
      axis->values.push_back(v);
    }
  } else {
    return fail(why, where + "expected V1,V2,... or START:STOP:STEP, got '" + body + "'");
  }
  for (std::size_t i = 0; i < axis->values.size(); ++i) {
    std::string reason;
    if (!info.check(axis->values[i], &reason)) return fail(why, where + reason);
    for (std::size_t j = 0; j < i; ++j) {
      if (axis->values[i] == axis->values[j]) {
        return fail(why, where + "value " + value_text(axis->values[i]) + " listed twice");
      }
    }
  }
  return true;
}

bool parse_grid(const std::vector<std::string>& grid, std::vector<GridAxis>* axes, std::string* why) {
  axes->clear();
  for (const auto& text : grid) {
    GridAxis axis;
    if (!parse_axis(text, &axis, why)) return false;
    for (const auto& other : *axes) {
      if (other.key == axis.key) return fail(why, "--grid " + axis.key + ": swept twice");
    }
    axes->push_back(std::move(axis));
  }
  if (cell_count(*axes) == 0) {
    return fail(why, "--grid: more than " + std::to_string(kMaxCells) + " cells");
  }
  return true;
}

int cell_count(const std::vector<GridAxis>& axes) {
  double n = 1.0;
  for (const auto& a : axes) n *= static_cast<double>(a.values.size());
  return n > kMaxCells ? 0 : static_cast<int>(n);
}

std::vector<int> cell_at(const std::vector<GridAxis>& axes, int index) {
  std::vector<int> at(axes.size(), 0);
  for (std::size_t k = axes.size(); k-- > 0;) {
    const int n = static_cast<int>(axes[k].values.size());
    at[k] = index % n;
    index /= n;
  }
  return at;
}

bool cell_config(const RunConfig& base, const std::vector<GridAxis>& axes, int index,
                 RunConfig* config, std::string* why) {
  const auto at = cell_at(axes, index);
  Values values;
  std::string cell;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    values.emplace_back(axes[k].key, axes[k].values[static_cast<std::size_t>(at[k])]);
    cell += (cell.empty() ? "" : ", ") + axes[k].key + "=" + value_text(values.back().second);
  }
  *config = base;
  std::string reason;
  if (!run_schema().apply(values, config, &reason)) {
    return fail(why, "--grid cell " + cell + ": " + reason);
  }
  return true;
}

std::vector<GridEpisode> grid_episodes(const std::vector<GridAxis>& axes, int trials,
                                       const std::vector<int>& planner_ids, std::uint64_t seed) {
  std::vector<GridEpisode> out;
  const int cells = cell_count(axes);
  out.reserve(static_cast<std::size_t>(cells) * static_cast<std::size_t>(trials) * planner_ids.size());
  for (int c = 0; c < cells; ++c) {
    const auto at = cell_at(axes, c);
    for (int t = 0; t < trials; ++t) {
      for (std::size_t p = 0; p < planner_ids.size(); ++p) {
        std::vector<std::uint64_t> indices(at.begin(), at.end());
        indices.push_back(static_cast<std::uint64_t>(t));
        indices.push_back(static_cast<std::uint64_t>(planner_ids[p]));
        GridEpisode e;
        e.index = static_cast<int>(out.size());
        e.cell = c;
        e.trial = t;
        e.planner = static_cast<int>(p);
        e.seed = sim::derive_seed(seed, indices);
        out.push_back(e);
      }
    }
  }
  return out;
}

}  // namespace stoft::config
