#pragma once
// Number text for the simulation commands: the shortest decimal that reads back to the same
// double (so CSV files merge and compare exactly), and strict unsigned integers.

#include <cstdint>
#include <string>

namespace stoft::reports {

std::string format_number(double x);
// The whole text must be a non-negative decimal integer that fits 64 bits.
bool parse_seed(const std::string& text, std::uint64_t* value);
// Fixed-point text with `decimals` digits after the point (printf's %.*f: "nan" for NaN).
std::string fixed(double x, int decimals);
// The whole text as a double (from_chars: "nan" and "inf" too); false for empty or trailing text.
bool parse_number(const std::string& text, double* x);

}  // namespace stoft::reports
