#include "stoft/config/schema.h"

#include <charconv>
#include <cstdio>
#include <set>
#include "stoft/config/axis.h"
#include "stoft/config/document.h"
#include "stoft/model/fail.h"

namespace stoft::config {
namespace {

// The shortest %g form that reads back as the same double (2, not 2.0; 0.1, not 0.1000...).
std::string number_text(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
    double back = 0.0;
    std::from_chars(buffer, buffer + std::char_traits<char>::length(buffer), back);
    if (back == x) break;
  }
  return buffer;
}

bool parse_double(const std::string& text, double* x) {
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *x);
  return ec == std::errc() && ptr == end && std::isfinite(*x);
}

// A value as a message shows it: one line, short, invalid UTF-8 replaced (dump() would throw).
std::string shown(const Json& value) {
  return shown_text(value.dump(-1, ' ', false, Json::error_handler_t::replace));
}

bool flatten_into(const Json& tree, const std::string& prefix, Values* values,
                  std::set<std::string>* seen, std::string* why) {
  for (const auto& [name, value] : tree.items()) {
    if (name.empty()) return fail(why, prefix + ": empty key");
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (value.is_object()) {
      if (value.empty()) return fail(why, key + ": an empty section");
      if (!flatten_into(value, key, values, seen, why)) return false;
      continue;
    }
    if (!seen->insert(key).second) return fail(why, key + ": given twice");
    values->emplace_back(key, value);
  }
  return true;
}

}  // namespace

std::string_view to_string(Kind kind) {
  switch (kind) {
    case Kind::number: return "number";
    case Kind::integer: return "integer";
    case Kind::boolean: return "boolean";
    case Kind::choice: return "choice";
    case Kind::vector3: return "vector3";
    case Kind::list: return "list";
    case Kind::numbers: return "numbers";
    case Kind::text: return "text";
  }
  return "?";
}

bool KeyInfo::check(const Json& value, std::string* why) const {
  auto in_range = [this](double x) {
    return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  };
  auto out_of_range = [this, why](const std::string& got) {
    return fail(why, "must be in " + range_text() + (unit.empty() ? "" : " " + unit) + ", got " + got);
  };
  if (nullable && value.is_null()) return true;
  switch (kind) {
    case Kind::number:
      if (!value.is_number()) return fail(why, "expected a number, got " + shown(value));
      if (!std::isfinite(value.get<double>())) return fail(why, "must be finite");
      if (!in_range(value.get<double>())) return out_of_range(shown(value));
      return true;
    case Kind::integer:
      if (!value.is_number_integer()) {
        // 3.0 from a file is an integer-valued float: accepted, 3.5 is not.
        if (!value.is_number_float() || std::floor(value.get<double>()) != value.get<double>() ||
            std::abs(value.get<double>()) > 1e15) {
          return fail(why, "expected an integer, got " + shown(value));
        }
      }
      if (value.is_number_unsigned() && value.get<std::uint64_t>() > (1ULL << 53)) {
        return out_of_range(shown(value));
      }
      if (!in_range(value.get<double>())) return out_of_range(shown(value));
      return true;
    case Kind::boolean:
      if (!value.is_boolean()) return fail(why, "expected true or false, got " + shown(value));
      return true;
    case Kind::choice: {
      if (!value.is_string()) return fail(why, "expected one of " + range_text() + ", got " + shown(value));
      for (const auto& c : choices) {
        if (value.get<std::string>() == c) return true;
      }
      return fail(why, "expected one of " + range_text() + ", got '" + value.get<std::string>() + "'");
    }
    case Kind::vector3:
      if (!value.is_array() || value.size() != 3) {
        return fail(why, "expected a list of 3 numbers, got " + shown(value));
      }
      for (const auto& v : value) {
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
          return fail(why, "expected a list of 3 finite numbers, got " + shown(value));
        }
        if (!in_range(v.get<double>())) return out_of_range(shown(value));
      }
      return true;
    case Kind::numbers: {
      const std::string expected =
          entries > 0 ? "a list of " + std::to_string(entries) + " finite numbers" : "a list of finite numbers";
      if (!value.is_array() || value.empty() || (entries > 0 && value.size() != entries)) {
        return fail(why, "expected " + expected + ", got " + shown(value));
      }
      for (const auto& v : value) {
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
          return fail(why, "expected " + expected + ", got " + shown(value));
        }
        if (!in_range(v.get<double>())) return out_of_range(shown(value));
      }
      return true;
    }
    case Kind::list: {
      if (!value.is_array()) return fail(why, "expected a list of strings, got " + shown(value));
      std::set<std::string> seen;
      for (const auto& v : value) {
        if (!v.is_string()) return fail(why, "expected a list of strings, got " + shown(value));
        if (!choices.empty()) {
          bool known = false;
          for (const auto& c : choices) known = known || c == v.get<std::string>();
          if (!known) {
            return fail(why, "unknown entry '" + v.get<std::string>() + "' (valid: " + range_text() + ")");
          }
        }
        if (!seen.insert(v.get<std::string>()).second) {
          return fail(why, "'" + v.get<std::string>() + "' listed twice");
        }
      }
      return true;
    }
    case Kind::text:
      if (!value.is_string()) return fail(why, "expected a string, got " + shown(value));
      return true;
  }
  return fail(why, "unknown kind");
}

std::string KeyInfo::range_text() const {
  if (kind == Kind::boolean || kind == Kind::text) return "";
  if (kind == Kind::choice || kind == Kind::list) {
    std::string out;
    for (const auto& c : choices) out += (out.empty() ? "" : "|") + c;
    return out;
  }
  return std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
         (hi_open ? ")" : "]") + (nullable ? " or none" : "");
}

bool parse_text(const KeyInfo& key, const std::string& text, Json* value, std::string* why) {
  if (key.nullable && text == "none") {
    *value = nullptr;
    return true;
  }
  switch (key.kind) {
    case Kind::number: {
      double x = 0.0;
      if (!parse_double(text, &x)) return fail(why, "expected a finite number, got '" + text + "'");
      *value = x;
      return true;
    }
    case Kind::integer: {
      long long x = 0;
      const char* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, x);
      if (text.empty() || ec != std::errc() || ptr != end) {
        return fail(why, "expected an integer, got '" + text + "'");
      }
      *value = x;
      return true;
    }
    case Kind::boolean:
      if (text == "true") {
        *value = true;
      } else if (text == "false") {
        *value = false;
      } else {
        return fail(why, "expected true or false, got '" + text + "'");
      }
      return true;
    case Kind::choice:
      *value = text;
      return true;
    case Kind::vector3: {
      const auto parts = split(text, ',');
      Json v = Json::array();
      for (const auto& p : parts) {
        double x = 0.0;
        if (parts.size() != 3 || !parse_double(p, &x)) {
          return fail(why, "expected X,Y,Z (3 finite numbers), got '" + text + "'");
        }
        v.push_back(x);
      }
      *value = v;
      return true;
    }
    case Kind::numbers: {
      Json v = Json::array();
      for (const auto& p : split(text, ',')) {
        double x = 0.0;
        if (!parse_double(p, &x)) return fail(why, "expected A,B,... (finite numbers), got '" + text + "'");
        v.push_back(x);
      }
      *value = v;
      return true;
    }
    case Kind::list: {
      Json v = Json::array();
      if (!text.empty()) {
        for (const auto& p : split(text, ';')) v.push_back(p);
      }
      *value = v;
      return true;
    }
    case Kind::text:
      *value = text;
      return true;
  }
  return fail(why, "unknown kind");
}

void put_value(Values* values, const std::string& key, const Json& value) {
  for (auto& [name, old] : *values) {
    if (name == key) {
      old = value;
      return;
    }
  }
  values->emplace_back(key, value);
}

std::string value_text(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_array()) {
    std::string out;
    const bool strings = !value.empty() && value[0].is_string();
    for (const auto& v : value) {
      if (!out.empty()) out += strings ? ';' : ' ';
      out += value_text(v);
    }
    return out;
  }
  if (value.is_number_float()) return number_text(value.get<double>());
  return value.dump();
}

bool flatten(const Json& tree, Values* values, std::string* why) {
  values->clear();
  if (!tree.is_object()) return fail(why, "configuration: expected a mapping of keys, got " + std::string(tree.type_name()));
  std::set<std::string> seen;
  return flatten_into(tree, "", values, &seen, why);
}

}  // namespace stoft::config
