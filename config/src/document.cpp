#include "stoft/config/document.h"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace stoft::config {
namespace {

using nlohmann::json;

bool ends_with(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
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
    if (parse_plain_double(text, &value)) return value;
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
  auto where = [&path] { return path.empty() ? std::string("the document") : shown_text(path); };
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
          *why = shown_text(field) + ": given twice (line " +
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
      return fail(shown_text(key_path(stack_.back().path, key)) + ": given twice");
    }
    key_ = std::move(key);
    return true;
  }
  bool parse_error(std::size_t position, const std::string& token,
                   const nlohmann::detail::exception& e) {
    if (e.id == 406) {  // a number beyond double's range
      return fail(here() + ": number out of range (" + shown_text(token) + ")");
    }
    std::string message = e.what();
    const auto tag_end = message.find("] ");
    if (tag_end != std::string::npos) message = message.substr(tag_end + 2);
    return fail("not valid JSON: " + shown_text(message) + " (byte " + std::to_string(position) + ")");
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
    return path.empty() ? "the document" : shown_text(path);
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

// 'text', shown on one line (appended piece by piece: GCC 12 warns falsely on "'" + string).
std::string quoted(const std::string& text) {
  std::string out = "'";
  out += shown_text(text);
  out += '\'';
  return out;
}

std::string read_file_text(const std::string& path, std::string* why) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxFileBytes) {
    *why = quoted(path) + " is larger than " + std::to_string(kMaxFileBytes >> 20) + " MiB";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = "cannot read " + quoted(path) + ": " + std::strerror(errno);
    return {};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    *why = "cannot read " + quoted(path) + ": " + std::strerror(errno);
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

}  // namespace

bool parse_plain_double(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) return false;
  }
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, *value, std::chars_format::general);
  return ec == std::errc() && ptr == end;
}

std::string shown_text(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  constexpr std::size_t kLongest = 80;
  if (text.size() > kLongest) {
    text.resize(kLongest - 3);
    text += "...";
  }
  return text;
}

bool read_document(const std::string& path, json* document, std::string* why) {
  std::string text = read_file_text(path, why);
  if (!why->empty()) return false;
  bool as_json = ends_with(path, ".json");
  if (!as_json && !ends_with(path, ".yaml") && !ends_with(path, ".yml")) {
    auto first = text.find_first_not_of(" \t\r\n");
    as_json = first != std::string::npos && (text[first] == '{' || text[first] == '[');
  }
  return parse_document(text, as_json, path, document, why);
}

bool parse_document(const std::string& text, bool as_json, const std::string& name, json* document,
                    std::string* why) {
  if (as_json) {
    json parsed;
    JsonBuilder builder(&parsed);
    if (!json::sax_parse(text, &builder) || !builder.error().empty()) {
      *why = quoted(name) + ": " +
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
    *why = quoted(name) + " is not valid YAML: line " + std::to_string(e.mark.line + 1) +
           ", column " + std::to_string(e.mark.column + 1) + ": " + one_line(e.msg);
    return false;
  } catch (const YAML::Exception& e) {
    *why = quoted(name) + " is not valid YAML: " + one_line(e.what());
    return false;
  }
  std::string detail;
  YamlBudget budget;
  json parsed;
  if (!yaml_to_json(root, "", 0, budget, &parsed, &detail)) {
    *why = quoted(name) + ": " + detail;
    return false;
  }
  *document = std::move(parsed);
  return true;
}

}  // namespace stoft::config
