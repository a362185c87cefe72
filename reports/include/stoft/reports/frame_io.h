#pragma once
// The frame set's index file (frames.csv): one row per frame with its truth (sim/frame_set.h),
// read back by `stoft frames evaluate|bench`, `stoft perceive` and the tests.

#include <string>
#include <vector>

#include "stoft/sim/frame_set.h"

namespace stoft::reports {

struct FrameRow {
  std::string file;  // PNG, relative to the set's directory
  sim::FrameTruth truth;
};

const std::string& frame_csv_header();
std::string frame_csv_row(const FrameRow& row);
// False with "<path>:<line>: <field>: ..." on a malformed file.
bool read_frame_csv(const std::string& path, std::vector<FrameRow>* rows, std::string* why);

}  // namespace stoft::reports
