#pragma once
// The seeded generator behind `stoft dataset kicks` and datasets/kicks-200.json.
//
// Output depends only on (count, seed): std::mt19937_64 is fully specified by the standard,
// and the uniform draws come from its raw 64-bit output (std::uniform_real_distribution is
// implementation-defined across standard libraries). Values are rounded to 0.1 mm, 0.1 mm/s
// so the committed file reads well and does not hinge on the last bit of libm.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace stoft::cli {

// {"generator": "stoft dataset kicks", "seed": .., "count": .., "problems": [...]}, each
// problem in the problem_io schema with "id" and a descriptive "name".
nlohmann::json generate_kick_dataset(int count, std::uint64_t seed);

// The file text: one problem per line, so that diffs of a regenerated set stay readable.
std::string kick_dataset_text(const nlohmann::json& dataset);

}  // namespace stoft::cli
