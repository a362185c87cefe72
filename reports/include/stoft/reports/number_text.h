#pragma once
// Number text for the simulation commands: the shortest decimal that reads back to the same
// double (so CSV files merge and compare exactly), and strict unsigned integers.

#include <cstdint>
#include <string>

namespace stoft::reports {

std::string format_number(double x);
// The whole text must be a non-negative decimal integer that fits 64 bits.
bool parse_seed(const std::string& text, std::uint64_t* value);

}  // namespace stoft::reports
