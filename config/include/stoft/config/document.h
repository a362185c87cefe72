#pragma once
// Configuration and problem documents: YAML or JSON text into JSON, refusing by path what would
// make a tree ambiguous or unbounded: a key given twice, nesting deeper than 64 levels (a YAML
// alias that refers to itself), aliases that expand past two million values, files over
// 256 MiB, JSON numbers beyond double's range. One reader for the offline commands' files and
// the robot's runtime file alike (it needs nothing but yaml-cpp and nlohmann::json).

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace stoft::config {

// Reads a YAML or JSON file into JSON. The format follows the extension (.json, .yaml, .yml)
// and otherwise the content (a leading '{' or '[' means JSON). YAML scalars become integers,
// floats (.inf/.nan included, so they can be refused by name later), booleans, null or
// strings; quoted scalars always stay strings.
bool read_document(const std::string& path, nlohmann::json* document, std::string* why);

// The same on text already read; messages call it `name`.
bool parse_document(const std::string& text, bool as_json, const std::string& name,
                    nlohmann::json* document, std::string* why);

// The whole text as one double (a leading '+' allowed, as YAML and people write it; inf and
// nan spelled out are accepted, so callers check finiteness).
bool parse_plain_double(std::string_view text, double* value);

// Text as a message shows it: one line, at most 80 characters.
std::string shown_text(std::string text);

}  // namespace stoft::config
