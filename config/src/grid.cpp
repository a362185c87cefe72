#include "stoft/config/grid.h"

#include "stoft/model/fail.h"
#include "stoft/sim/random.h"

namespace stoft::config {

bool parse_axis(const std::string& text, GridAxis* axis, std::string* why) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    return fail(why, "--grid: expected KEY=V1,V2,... or KEY=START:STOP:STEP, got '" + text + "'");
  }
  axis->key = text.substr(0, eq);
  const Key<RunConfig>* key = run_schema().find(axis->key);
  if (key == nullptr || !sweepable(axis->key)) {
    return fail(why, "--grid " + axis->key + ": not a key a grid can sweep (see `stoft config schema`)");
  }
  return parse_axis_values(key->info, text.substr(eq + 1), axis, why);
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
