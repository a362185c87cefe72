#include "stoft/reports/number_text.h"

#include <array>
#include <charconv>
#include <cstdio>

namespace stoft::reports {

std::string format_number(double x) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  return ec == std::errc() ? std::string(buffer.data(), end) : std::string("nan");
}

bool parse_seed(const std::string& text, std::uint64_t* value) {
  std::uint64_t x = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (text.empty() || ec != std::errc() || ptr != end) return false;
  *value = x;
  return true;
}

std::string fixed(double x, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, x);
  return buffer;
}

bool parse_number(const std::string& text, double* x) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *x);
  return ec == std::errc() && ptr == end;
}

}  // namespace stoft::reports
