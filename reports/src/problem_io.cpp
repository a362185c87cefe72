#include "stoft/reports/problem_io.h"

#include <cerrno>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string_view>

#include <yaml-cpp/yaml.h>

namespace stoft::reports {
namespace {

using nlohmann::json;
using planners::FootState;
using planners::SwingMode;
using planners::SwingSpec;

bool ends_with(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

// std::from_chars refuses a leading '+', which people (and YAML) write.
bool parse_double_exact(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) return false;
  }
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, *value, std::chars_format::general);
  return ec == std::errc() && ptr == end;
}

// --- YAML -> JSON ----------------------------------------------------------------------------

// The shape of a decimal number (digits, optional point, optional exponent), sign first.
bool double_syntax(std::string_view t) {
  std::size_t i = 0;
  if (i < t.size() && t[i] == '-') ++i;
  std::size_t digits = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exponent = 0;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == t.size();
}

// Budgets on a document's shape (YAML aliases can make a small file a huge or endless tree;
// JSON nests as deep as its brackets). Far beyond any problem file or problem set.
constexpr int kMaxDepth = 64;
constexpr long kMaxNodes = 2'000'000;
constexpr std::uintmax_t kMaxFileBytes = 256u << 20;

std::string index_path(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}
std::string key_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
// A path or key shown in a message: one line, so the message stays one line, and short (the
// path into a self-referring alias is as deep as the budget allows).
std::string shown(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  constexpr std::size_t kLongest = 80;
  if (text.size() > kLongest) text = text.substr(0, kLongest - 3) + "...";
  return text;
}

// YAML 1.2 core schema resolution for plain (unquoted) scalars.
json yaml_plain_scalar(const std::string& text) {
  if (text.empty() || text == "~" || text == "null" || text == "Null" || text == "NULL") {
    return nullptr;
  }
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  static constexpr std::string_view kInf[] = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
  static constexpr std::string_view kNegInf[] = {"-.inf", "-.Inf", "-.INF"};
  static constexpr std::string_view kNan[] = {".nan", ".NaN", ".NAN"};
  for (auto s : kInf) {
    if (text == s) return std::numeric_limits<double>::infinity();
  }
  for (auto s : kNegInf) {
    if (text == s) return -std::numeric_limits<double>::infinity();
  }
  for (auto s : kNan) {
    if (text == s) return std::numeric_limits<double>::quiet_NaN();
  }
  // Only digits, signs, points and exponents can be a number; this keeps words such as "inf"
  // or "nan" (which from_chars would accept) as the strings YAML says they are.
  bool numeric = text.find_first_not_of("0123456789+-.eE") == std::string::npos &&
                 text.find_first_of("0123456789") != std::string::npos;
  if (numeric) {
    std::string_view digits = text;
    if (digits.front() == '+') digits.remove_prefix(1);
    std::int64_t integer = 0;
    const char* end = digits.data() + digits.size();
    auto [ptr, ec] = std::from_chars(digits.data(), end, integer);
    if (ec == std::errc() && ptr == end) return integer;
    double value = 0.0;
    if (parse_double_exact(text, &value)) return value;
    // Out of double's range: strtod gives +-inf for an overflow (which the readers refuse by
    // name as not finite) and 0 or a subnormal for an underflow, as JSON's parser does.
    std::string_view body = text;
    if (!body.empty() && body.front() == '+') body.remove_prefix(1);
    if (!body.empty() && body.front() != '+' && double_syntax(body)) {
      return std::strtod(std::string(body).c_str(), nullptr);
    }
  }
  return text;
}

struct YamlBudget {
  long nodes = 0;
};

bool yaml_to_json(const YAML::Node& node, const std::string& path, int depth, YamlBudget& budget,
                  json* out, std::string* why) {
  auto where = [&path] { return path.empty() ? std::string("the document") : shown(path); };
  if (depth > kMaxDepth) {
    *why = where() + ": nested deeper than " + std::to_string(kMaxDepth) +
           " levels (a YAML alias that refers to itself?)";
    return false;
  }
  if (++budget.nodes > kMaxNodes) {
    *why = where() + ": the document expands to more than " + std::to_string(kMaxNodes) +
           " values (YAML aliases repeated too often)";
    return false;
  }
  switch (node.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      *out = nullptr;
      return true;
    case YAML::NodeType::Scalar:
      // yaml-cpp tags quoted scalars "!": they are strings whatever they spell.
      *out = node.Tag() == "!" ? json(node.Scalar()) : yaml_plain_scalar(node.Scalar());
      return true;
    case YAML::NodeType::Sequence: {
      *out = json::array();
      for (const auto& item : node) {
        json value;
        if (!yaml_to_json(item, index_path(path, out->size()), depth + 1, budget, &value, why)) {
          return false;
        }
        out->push_back(std::move(value));
      }
      return true;
    }
    case YAML::NodeType::Map: {
      *out = json::object();
      for (const auto& item : node) {
        if (!item.first.IsScalar()) {
          *why = "line " + std::to_string(item.first.Mark().line + 1) +
                 ": mapping keys must be plain names";
          return false;
        }
        const std::string& key = item.first.Scalar();
        const std::string field = key_path(path, key);
        if (out->contains(key)) {
          *why = shown(field) + ": given twice (line " +
                 std::to_string(item.first.Mark().line + 1) + ")";
          return false;
        }
        json value;
        if (!yaml_to_json(item.second, field, depth + 1, budget, &value, why)) return false;
        (*out)[key] = std::move(value);
      }
      return true;
    }
  }
  *why = where() + ": unsupported YAML node";
  return false;
}

// Builds a JSON document from nlohmann's SAX events, so that a refusal can name the field:
// numbers out of double's range, keys given twice and nesting deeper than kMaxDepth.
class JsonBuilder {
 public:
  explicit JsonBuilder(json* root) : root_(root) {}
  const std::string& error() const { return error_; }

  bool null() { return value(nullptr); }
  bool boolean(bool b) { return value(b); }
  bool number_integer(json::number_integer_t x) { return value(x); }
  bool number_unsigned(json::number_unsigned_t x) { return value(x); }
  bool number_float(json::number_float_t x, const std::string&) { return value(x); }
  bool string(json::string_t& text) { return value(std::move(text)); }
  bool binary(json::binary_t&) { return fail(here() + ": binary values are not accepted"); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& key) {
    if (stack_.back().node->contains(key)) {
      return fail(shown(key_path(stack_.back().path, key)) + ": given twice");
    }
    key_ = std::move(key);
    return true;
  }
  bool parse_error(std::size_t position, const std::string& token,
                   const nlohmann::detail::exception& e) {
    if (e.id == 406) {  // a number beyond double's range
      return fail(here() + ": number out of range (" + shown(token) + ")");
    }
    std::string message = e.what();
    const auto tag_end = message.find("] ");
    if (tag_end != std::string::npos) message = message.substr(tag_end + 2);
    return fail("not valid JSON: " + shown(message) + " (byte " + std::to_string(position) + ")");
  }

 private:
  struct Level {
    json* node;
    std::string path;
  };

  // The path of the value about to be added.
  std::string here_path() const {
    if (stack_.empty()) return "";
    const Level& top = stack_.back();
    return top.node->is_object() ? key_path(top.path, key_) : index_path(top.path, top.node->size());
  }
  std::string here() const {
    const std::string path = here_path();
    return path.empty() ? "the document" : shown(path);
  }
  bool fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return false;
  }
  json* place(json&& v) {
    if (stack_.empty()) {
      *root_ = std::move(v);
      return root_;
    }
    json& top = *stack_.back().node;
    if (top.is_object()) return &(top[key_] = std::move(v));
    top.push_back(std::move(v));
    return &top.back();
  }
  bool value(json&& v) {
    place(std::move(v));
    return true;
  }
  bool open(json&& container) {
    if (static_cast<int>(stack_.size()) >= kMaxDepth) {
      return fail(here() + ": nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    std::string path = here_path();
    json* node = place(std::move(container));
    stack_.push_back({node, std::move(path)});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  json* root_;
  std::vector<Level> stack_;
  std::string key_;
  std::string error_;
};

// --- JSON -> SwingSpec -----------------------------------------------------------------------

std::string describe(const json& value) {
  if (value.is_string()) return "string \"" + shown(value.get<std::string>()) + "\"";
  return std::string(value.type_name());
}

// Walks one problem document, naming every field by its dotted path.
class Reader {
 public:
  explicit Reader(std::string* why) : why_(why) {}

  bool fail(const std::string& field, const std::string& reason) {
    if (why_ != nullptr) *why_ = field.empty() ? reason : field + ": " + reason;
    return false;
  }

  // Checks that `value` is an object whose keys all belong to `keys`.
  bool object(const json& value, const std::string& field,
              std::initializer_list<std::string_view> keys) {
    if (!value.is_object()) return fail(field, "expected a mapping, got " + describe(value));
    for (const auto& item : value.items()) {
      bool known = false;
      for (auto key : keys) known = known || item.key() == key;
      if (!known) return fail("", "unknown key '" + shown(join(field, item.key())) + "'");
    }
    return true;
  }

  bool number(const json& value, const std::string& field, double* out) {
    if (!value.is_number()) return fail(field, "expected a number, got " + describe(value));
    double x = value.get<double>();
    if (!std::isfinite(x)) return fail(field, "not a finite number (or out of range)");
    *out = x;
    return true;
  }

  bool integer(const json& value, const std::string& field, int* out) {
    if (!value.is_number_integer()) {
      return fail(field, "expected an integer, got " +
                             (value.is_number() ? "a fractional number" : describe(value)));
    }
    // Limits far beyond any sane count keep the int conversion defined; validate() judges
    // the actual range.
    constexpr std::int64_t kBound = 1'000'000'000;
    const bool out_of_range =
        value.is_number_unsigned()
            ? value.get<std::uint64_t>() > std::uint64_t(kBound)
            : value.get<std::int64_t>() < -kBound || value.get<std::int64_t>() > kBound;
    if (out_of_range) return fail(field, "integer out of range (got " + value.dump() + ")");
    *out = static_cast<int>(value.get<std::int64_t>());
    return true;
  }

  bool vector3(const json& value, const std::string& field, Eigen::Vector3d* out) {
    if (!value.is_array() || value.size() != 3) {
      return fail(field, "expected a list of 3 numbers, got " +
                             (value.is_array() ? std::to_string(value.size()) + " entries"
                                               : describe(value)));
    }
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      if (!number(value[i], field + "[" + std::to_string(i) + "]", &v[i])) return false;
    }
    *out = v;
    return true;
  }

  bool foot_state(const json& value, const std::string& field, FootState* out) {
    if (!object(value, field, {"p", "v", "a"})) return false;
    FootState s = *out;
    if (value.contains("p") && !vector3(value["p"], field + ".p", &s.p)) return false;
    if (value.contains("v") && !vector3(value["v"], field + ".v", &s.v)) return false;
    if (value.contains("a") && !vector3(value["a"], field + ".a", &s.a)) return false;
    *out = s;
    return true;
  }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

 private:
  std::string* why_;
};

bool read_mode(Reader& r, const json& value, SwingMode* mode) {
  if (value.is_string()) {
    const auto& text = value.get_ref<const std::string&>();
    if (text == "kick") return *mode = SwingMode::kick, true;
    if (text == "walk") return *mode = SwingMode::walk, true;
  }
  return r.fail("mode", "expected \"kick\" or \"walk\", got " + describe(value));
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json foot_state_json(const FootState& s) {
  return json{{"p", vec(s.p)}, {"v", vec(s.v)}, {"a", vec(s.a)}};
}

std::string read_file_text(const std::string& path, std::string* why) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) {
    *why = "'" + shown(path) + "' is larger than " + std::to_string(kMaxFileBytes >> 20) + " MiB";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read '" + path + "': " + std::strerror(errno);
    return {};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    *why = "cannot read '" + path + "': " + std::strerror(errno);
    return {};
  }
  why->clear();
  return text.str();
}

std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

bool peek_mode(const json& problem, SwingMode* mode, std::string* why) {
  *mode = SwingMode::kick;
  if (!problem.is_object() || !problem.contains("mode")) return true;
  Reader r(why);
  return read_mode(r, problem["mode"], mode);
}

}  // namespace

bool parse_finite(const std::string& text, double* value) {
  double x = 0.0;
  if (!parse_double_exact(text, &x) || !std::isfinite(x)) return false;
  *value = x;
  return true;
}

bool parse_vector3(const std::string& text, Eigen::Vector3d* value) {
  Eigen::Vector3d v;
  std::size_t begin = 0;
  for (int i = 0; i < 3; ++i) {
    std::size_t comma = text.find(',', begin);
    if ((i < 2) != (comma != std::string::npos)) return false;
    std::string part = text.substr(begin, i < 2 ? comma - begin : std::string::npos);
    if (!parse_finite(part, &v[i])) return false;
    begin = comma + 1;
  }
  *value = v;
  return true;
}

bool read_document(const std::string& path, json* document, std::string* why) {
  std::string text = read_file_text(path, why);
  if (!why->empty()) return false;

  bool as_json = ends_with(path, ".json");
  if (!as_json && !ends_with(path, ".yaml") && !ends_with(path, ".yml")) {
    auto first = text.find_first_not_of(" \t\r\n");
    as_json = first != std::string::npos && (text[first] == '{' || text[first] == '[');
  }

  if (as_json) {
    json parsed;
    JsonBuilder builder(&parsed);
    if (!json::sax_parse(text, &builder) || !builder.error().empty()) {
      *why = "'" + shown(path) + "': " +
             (builder.error().empty() ? std::string("not valid JSON") : builder.error());
      return false;
    }
    *document = std::move(parsed);
    return true;
  }

  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    *why = "'" + path + "' is not valid YAML: line " + std::to_string(e.mark.line + 1) +
           ", column " + std::to_string(e.mark.column + 1) + ": " + one_line(e.msg);
    return false;
  } catch (const YAML::Exception& e) {
    *why = "'" + path + "' is not valid YAML: " + one_line(e.what());
    return false;
  }
  std::string detail;
  YamlBudget budget;
  json parsed;
  if (!yaml_to_json(root, "", 0, budget, &parsed, &detail)) {
    *why = "'" + shown(path) + "': " + detail;
    return false;
  }
  *document = std::move(parsed);
  return true;
}

bool problem_from_json(const json& problem, SwingSpec* spec, std::string* why) {
  Reader r(why);
  if (!r.object(problem, "",
                {"mode", "start", "kick_pos", "kick_vel", "foothold", "limits", "rho", "weights",
                 "samples_per_piece", "foot_radius", "hip_center", "workspace_radius",
                 "floor_height", "extra_waypoints", "max_extra_waypoints", "penalty_shape",
                 "penalty_smoothing", "penalty_rounds", "penalty_growth", "other_leg", "name",
                 "id"})) {
    return false;
  }
  // Fill a copy so that a refused document leaves *spec untouched.
  SwingSpec s = *spec;
  for (const auto& item : problem.items()) {
    const std::string& key = item.key();
    const json& value = item.value();
    bool ok = true;
    if (key == "mode") {
      ok = read_mode(r, value, &s.mode);
    } else if (key == "start") {
      ok = r.foot_state(value, key, &s.start);
    } else if (key == "kick_pos") {
      ok = r.vector3(value, key, &s.via);
    } else if (key == "kick_vel") {
      ok = r.vector3(value, key, &s.via_velocity);
    } else if (key == "foothold") {
      ok = r.foot_state(value, key, &s.end);
    } else if (key == "limits") {
      auto& l = s.limits;
      ok = r.object(value, key, {"v_max", "a_max", "t_max"}) &&
           (!value.contains("v_max") || r.number(value["v_max"], "limits.v_max", &l.v_max)) &&
           (!value.contains("a_max") || r.number(value["a_max"], "limits.a_max", &l.a_max)) &&
           (!value.contains("t_max") || r.number(value["t_max"], "limits.t_max", &l.t_max));
    } else if (key == "rho") {
      ok = r.number(value, key, &s.rho);
    } else if (key == "weights") {
      auto& w = s.weights;
      const std::pair<const char*, double*> fields[] = {
          {"time_bound", &w.time_bound}, {"velocity", &w.velocity},
          {"acceleration", &w.acceleration}, {"collision", &w.collision},
          {"workspace", &w.workspace}, {"floor", &w.floor}};
      ok = r.object(value, key,
                    {"time_bound", "velocity", "acceleration", "collision", "workspace", "floor"});
      for (const auto& [name, target] : fields) {
        if (ok && value.contains(name)) {
          ok = r.number(value[name], std::string("weights.") + name, target);
        }
      }
    } else if (key == "samples_per_piece") {
      ok = r.integer(value, key, &s.samples_per_piece);
    } else if (key == "foot_radius") {
      ok = r.number(value, key, &s.foot_radius);
    } else if (key == "hip_center") {
      ok = r.vector3(value, key, &s.hip_center);
    } else if (key == "workspace_radius") {
      ok = r.number(value, key, &s.workspace_radius);
    } else if (key == "floor_height") {
      // JSON cannot spell -inf, the planner's "no floor": null stands for it.
      if (value.is_null() ||
          (value.is_number() && value.get<double>() == -std::numeric_limits<double>::infinity())) {
        s.floor_height = -std::numeric_limits<double>::infinity();
      } else {
        ok = r.number(value, key, &s.floor_height);
      }
    } else if (key == "extra_waypoints") {
      ok = r.integer(value, key, &s.extra_waypoints);
    } else if (key == "max_extra_waypoints") {
      ok = r.integer(value, key, &s.max_extra_waypoints);
    } else if (key == "penalty_shape") {
      const std::string shape = value.is_string() ? value.get<std::string>() : std::string();
      if (shape == "smoothed_l1") {
        s.penalty_shape = planners::PenaltyShape::smoothed_l1;
      } else if (shape == "cubic") {
        s.penalty_shape = planners::PenaltyShape::cubic;
      } else {
        ok = r.fail(key, "expected \"smoothed_l1\" or \"cubic\", got " + describe(value));
      }
    } else if (key == "penalty_smoothing") {
      ok = r.number(value, key, &s.penalty_smoothing);
    } else if (key == "penalty_rounds") {
      ok = r.integer(value, key, &s.penalty_rounds);
    } else if (key == "penalty_growth") {
      ok = r.number(value, key, &s.penalty_growth);
    } else if (key == "other_leg") {
      if (!value.is_array()) {
        ok = r.fail(key, "expected a list of capsules, got " + describe(value));
      }
      std::vector<planners::Capsule> capsules;
      for (std::size_t i = 0; ok && i < value.size(); ++i) {
        const std::string field = "other_leg[" + std::to_string(i) + "]";
        const json& c = value[i];
        planners::Capsule capsule;
        ok = r.object(c, field, {"a", "b", "radius"});
        for (const char* part : {"a", "b", "radius"}) {
          if (ok && !c.contains(part)) ok = r.fail(field + "." + part, "missing");
        }
        ok = ok && r.vector3(c["a"], field + ".a", &capsule.a) &&
             r.vector3(c["b"], field + ".b", &capsule.b) &&
             r.number(c["radius"], field + ".radius", &capsule.radius);
        if (ok) capsules.push_back(capsule);
      }
      if (ok) s.other_leg = std::move(capsules);
    } else if (key == "name") {
      if (!value.is_string()) ok = r.fail(key, "expected a string, got " + describe(value));
    } else if (key == "id") {
      if (!value.is_string() && !value.is_number_integer()) {
        ok = r.fail(key, "expected a string or an integer, got " + describe(value));
      }
    }
    if (!ok) return false;
  }
  *spec = std::move(s);
  return true;
}

bool load_problem(const std::string& path, SwingSpec* spec, std::string* why) {
  json document;
  if (!read_document(path, &document, why)) return false;
  std::string detail;
  if (!problem_from_json(document, spec, &detail)) {
    *why = "'" + path + "': " + detail;
    return false;
  }
  return true;
}

SwingSpec default_spec(SwingMode mode) {
  if (mode == SwingMode::walk) {
    // A forward step of a typical gait for this size of robot, apex as in Hector's swing.
    return planners::default_walk_spec(Eigen::Vector3d(0.2, 0.0, 0.0), 0.08);
  }
  return planners::default_kick_spec();
}

bool spec_from_document(const json& problem, SwingSpec* spec, std::string* why) {
  SwingMode mode = SwingMode::kick;
  if (!peek_mode(problem, &mode, why)) return false;
  SwingSpec s = default_spec(mode);
  if (!problem_from_json(problem, &s, why)) return false;
  *spec = std::move(s);
  return true;
}

json problem_to_json(const SwingSpec& spec) {
  json other_leg = json::array();
  for (const auto& c : spec.other_leg) {
    other_leg.push_back(json{{"a", vec(c.a)}, {"b", vec(c.b)}, {"radius", c.radius}});
  }
  const auto& w = spec.weights;
  return json{
      {"mode", std::string(planners::to_string(spec.mode))},
      {"start", foot_state_json(spec.start)},
      {"kick_pos", vec(spec.via)},
      {"kick_vel", vec(spec.via_velocity)},
      {"foothold", foot_state_json(spec.end)},
      {"limits",
       {{"v_max", spec.limits.v_max}, {"a_max", spec.limits.a_max}, {"t_max", spec.limits.t_max}}},
      {"rho", spec.rho},
      {"weights",
       {{"time_bound", w.time_bound},
        {"velocity", w.velocity},
        {"acceleration", w.acceleration},
        {"collision", w.collision},
        {"workspace", w.workspace},
        {"floor", w.floor}}},
      {"samples_per_piece", spec.samples_per_piece},
      {"foot_radius", spec.foot_radius},
      {"hip_center", vec(spec.hip_center)},
      {"workspace_radius", spec.workspace_radius},
      {"floor_height", std::isinf(spec.floor_height) ? json(nullptr) : json(spec.floor_height)},
      {"extra_waypoints", spec.extra_waypoints},
      {"max_extra_waypoints", spec.max_extra_waypoints},
      {"penalty_shape", std::string(planners::to_string(spec.penalty_shape))},
      {"penalty_smoothing", spec.penalty_smoothing},
      {"penalty_rounds", spec.penalty_rounds},
      {"penalty_growth", spec.penalty_growth},
      {"other_leg", std::move(other_leg)},
  };
}

json solver_options_to_json(const solvers::Options& o) {
  return json{{"backend", o.backend},
              {"max_iterations", o.max_iterations},
              {"max_evaluations", o.max_evaluations},
              {"gradient_tolerance", o.gradient_tolerance},
              {"relative_cost_tolerance", o.relative_cost_tolerance},
              {"past", o.past},
              {"time_limit_s", o.time_limit_s},
              {"memory", o.memory},
              {"armijo", o.armijo},
              {"wolfe", o.wolfe},
              {"max_line_search", o.max_line_search},
              {"constraint_tolerance", o.constraint_tolerance}};
}

json plan_to_json(const SwingSpec& spec, const solvers::Options& options,
                  const planners::SwingPlan& plan, int samples) {
  const auto& c = plan.check;
  json out{
      {"status", std::string(planners::to_string(plan.status))},
      {"reason", plan.reason},
      {"solver", options.backend},
      {"mode", std::string(planners::to_string(spec.mode))},
      {"durations", plan.durations},
      {"impact_time", plan.impact_time},
      {"swing_time", plan.swing_time},
      {"cost", plan.cost},
      {"iterations", plan.summary.iterations},
      {"evaluations", plan.summary.evaluations},
      {"solve_time_us", plan.summary.wall_time_s * 1e6},
      {"max_speed", c.max_speed},
      {"max_accel", c.max_accel},
      {"min_clearance", c.min_clearance},
      {"max_hip_distance", c.max_hip_distance},
      {"min_floor_margin", c.min_floor_margin},
      {"max_duration", c.max_duration},
      {"backswing", c.backswing},
      {"termination", std::string(solvers::to_string(plan.summary.termination))},
      {"termination_message", plan.summary.message},
      {"problem", problem_to_json(spec)},
      {"solver_options", solver_options_to_json(options)},
  };
  if (samples >= 2) {
    json list = json::array();
    // A plan that failed before producing a trajectory has no states to report; zeros from
    // the empty trajectory would read as a real foot path.
    if (plan.trajectory.piece_count() == 0) samples = 0;
    const double total = plan.swing_time;
    for (int k = 0; k < samples; ++k) {
      // The last sample sits exactly at swing_time rather than at a rounded k * dt.
      const double t = k == samples - 1 ? total : total * k / (samples - 1);
      const auto point = plan.trajectory.at(t);
      list.push_back(json{{"t", t}, {"p", vec(point.p)}, {"v", vec(point.v)}, {"a", vec(point.a)}});
    }
    out["samples"] = std::move(list);
  }
  return out;
}

bool load_problem_set(const std::string& path, std::vector<NamedProblem>* problems,
                      std::string* why) {
  json document;
  if (!read_document(path, &document, why)) return false;
  const json* list = &document;
  if (document.is_object()) {
    std::string detail;
    Reader checker(&detail);
    if (!checker.object(document, "",
                        {"generator", "seed", "count", "config", "description", "problems"})) {
      *why = "'" + path + "': " + detail;
      return false;
    }
    if (!document.contains("problems")) {
      *why = "'" + path + "': problems: missing";
      return false;
    }
    list = &document["problems"];
  }
  if (!list->is_array()) {
    *why = "'" + path + "': problems: expected a list of problems, got " + describe(*list);
    return false;
  }
  std::vector<NamedProblem> out;
  out.reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    const json& entry = (*list)[i];
    NamedProblem named;
    named.id = "#" + std::to_string(i);
    if (entry.is_object() && entry.contains("id")) {
      const json& id = entry["id"];
      named.id = id.is_string() ? id.get<std::string>() : id.dump();
    }
    std::string detail;
    if (!spec_from_document(entry, &named.spec, &detail) || !named.spec.validate(&detail)) {
      *why = "'" + path + "': problems[" + std::to_string(i) + "] (id " + named.id + "): " + detail;
      return false;
    }
    out.push_back(std::move(named));
  }
  *problems = std::move(out);
  return true;
}

}  // namespace stoft::reports
