#pragma once
// Shared checks for the validate() of the ball-side options structs, so that every refusal
// names its field in the same words: "noise: must be >= 0 (got -1)".

#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>

namespace stoft::planners::detail {

struct SignedField {
  const char* name;
  double value;
  bool zero_allowed;  // >= 0 rather than > 0
};

// False for the first field that is not finite or has the wrong sign, *why naming it.
inline bool check_signs(std::initializer_list<SignedField> fields, std::string* why) {
  for (const SignedField& f : fields) {
    if (std::isfinite(f.value) && (f.zero_allowed ? f.value >= 0.0 : f.value > 0.0)) continue;
    std::ostringstream m;
    m << f.name << ": must be finite and " << (f.zero_allowed ? ">= 0" : "> 0") << " (got "
      << f.value << ")";
    if (why) *why = m.str();
    return false;
  }
  return true;
}

// False unless lo <= value <= hi, *why naming the field.
inline bool check_range(const char* name, double value, double lo, double hi, std::string* why) {
  if (value >= lo && value <= hi) return true;  // false for NaN too
  std::ostringstream m;
  m << name << ": must be in [" << lo << ", " << hi << "] (got " << value << ")";
  if (why) *why = m.str();
  return false;
}

}  // namespace stoft::planners::detail
