#include "stoft/config/axis.h"

#include <charconv>
#include <cmath>

#include "stoft/model/fail.h"

namespace stoft::config {
namespace {

bool strict_double(const std::string& text, double* x) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *x);
  return ec == std::errc() && ptr == end && std::isfinite(*x);
}

// START:STOP:STEP of a number or integer key into axis->values.
bool range_values(const KeyInfo& info, const std::string& body, const std::vector<std::string>& range,
                  const std::string& where, GridAxis* axis, std::string* why) {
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
  return true;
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

bool parse_axis_values(const KeyInfo& info, const std::string& body, GridAxis* axis,
                       std::string* why) {
  axis->values.clear();
  const std::string where = "--grid " + axis->key + ": ";
  const auto range = split(body, ':');
  if (range.size() == 3 && (info.kind == Kind::number || info.kind == Kind::integer)) {
    if (!range_values(info, body, range, where, axis, why)) return false;
  } else if (range.size() == 1) {
    const bool lists = info.kind == Kind::vector3 || info.kind == Kind::numbers;
    const auto parts = split(body, lists ? ';' : ',');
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

int cell_count(const std::vector<GridAxis>& axes, double most) {
  double n = 1.0;
  for (const auto& a : axes) n *= static_cast<double>(a.values.size());
  return n > most ? 0 : static_cast<int>(n);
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

}  // namespace stoft::config
