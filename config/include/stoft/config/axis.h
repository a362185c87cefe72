#pragma once
// Grid axes over any schema table's keys (config/schema.h): one key and the values it takes,
// and the cells of several axes' Cartesian product (the first axis varies slowest). The sweep's
// grid (config/grid.h) and `stoft plan --grid` both expand their axes here.

#include <string>
#include <vector>

#include "stoft/config/schema.h"

namespace stoft::config {

// The most values one axis may take, and the most cells a sweep's grid may have.
inline constexpr int kMaxAxisValues = 10'000;
inline constexpr int kMaxCells = 20'000;

struct GridAxis {
  std::string key;
  std::vector<Json> values;  // each passed the key's check
};

// The fields of `text` between each `sep` (one empty field for empty text; no trimming).
std::vector<std::string> split(const std::string& text, char sep);

// The values of `key` from the text after "KEY=": V1,V2,... or, for number and integer keys,
// START:STOP:STEP (STOP included when the steps reach it within 1e-9 of a step; values
// rounded to 1e-9). Vector and number-list keys take ';'-separated values (each "X,Y,Z" or
// "A,B,..."). Each value is checked against the key's type and range, and a value listed
// twice is refused; *why starts "--grid KEY: ".
bool parse_axis_values(const KeyInfo& key, const std::string& body, GridAxis* axis,
                       std::string* why);

// The number of cells (1 for no axes); 0 when over `most`.
int cell_count(const std::vector<GridAxis>& axes, double most = kMaxCells);
// Cell `index`'s value index on every axis (first axis slowest).
std::vector<int> cell_at(const std::vector<GridAxis>& axes, int index);

}  // namespace stoft::config
