#pragma once
// Configuration schema: one table of keys per Options struct, mounted into one tree of dotted
// names (`planner.rho`, `limits.v_max`, `controller.swing_gains.kp`). A key carries its type,
// unit, range, one-line description and the getter/setter on its struct; the default is what
// the getter reads from a default-constructed struct, so it is never written twice. The loader
// (apply), `stoft config show` (to_tree) and `stoft config schema` (describe) all walk the same
// table, so they cannot drift. After the values are set, each table's checks run: the structs'
// own validate(std::string*), whose leading field name is rewritten into the dotted key.
//
// Values are JSON (what the YAML/JSON readers of cli/ produce, duplicate keys and recursive
// aliases already refused there); text values (--set KEY=VALUE, --grid) go through
// parse_text, which gives the same JSON a file would.

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace stoft::config {

using Json = nlohmann::ordered_json;

enum class Kind {
  number,   // finite double
  integer,  // whole number
  boolean,  // true / false
  choice,   // one of KeyInfo::choices
  vector3,  // three finite numbers ([x, y, z]; text "x,y,z")
  list,     // a list of strings (text: ';'-separated)
  numbers,  // a list of finite numbers ([a, b, ...]; text "a,b,...", as a vector3's), each
            // in the key's range, KeyInfo::entries of them when set
  text,     // a string (a path, a name)
};
std::string_view to_string(Kind kind);

inline constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct KeyInfo {
  std::string name;  // dotted; relative to its table until mounted
  Kind kind = Kind::number;
  std::string unit;  // "" when dimensionless
  // Accepted range of a number, an integer or each vector entry (inclusive unless *_open).
  double lo = -kUnbounded;
  double hi = kUnbounded;
  bool lo_open = false;
  bool hi_open = false;
  std::vector<std::string> choices;  // Kind::choice (and each entry of a Kind::list when set)
  std::string description;
  // Kind::numbers: exactly this many entries; 0: any number of them, at least one.
  std::size_t entries = 0;
  // null (text "none") is a value too: the setting is off (a problem's floor_height).
  bool nullable = false;

  // The value has this key's type and lies in its range; *why says why not (without the key).
  bool check(const Json& value, std::string* why) const;
  // "[0, 1]", "(0, inf)", "stoft|baseline", "" for booleans.
  std::string range_text() const;
};

// Text as a command line gives it (--set, --grid) into the JSON value a file would hold:
// numbers strictly (the whole text, finite), integers whole, booleans true/false, vectors
// "x,y,z", number lists "a,b,...", string lists ';'-separated, "none" for a nullable key's null. The value is then check()ed by the caller.
bool parse_text(const KeyInfo& key, const std::string& text, Json* value, std::string* why);

// A value as one CSV/label field: numbers in their shortest round-trip form, vectors with
// spaces between the entries (no commas), lists with ';'.
std::string value_text(const Json& value);

// Dotted keys and their values, in the order given.
using Values = std::vector<std::pair<std::string, Json>>;

// Appends `value` under `key`, replacing an earlier value of the same key in place (a later
// source wins, the order stays the first one's).
void put_value(Values* values, const std::string& key, const Json& value);

// Nested objects into dotted keys ({"limits": {"v_max": 4}} and {"limits.v_max": 4} alike);
// arrays and scalars are leaves. A key named twice (nested and dotted) is refused by name.
bool flatten(const Json& tree, Values* values, std::string* why);

template <class T>
struct Key {
  KeyInfo info;
  std::function<Json(const T&)> get;
  std::function<void(T&, const Json&)> set;  // called with values that passed info.check
};

template <class T>
class Table {
 public:
  // A struct-level check (usually T::validate) whose message starts with a field name; each
  // (from, to) rename turns a leading "from" into "to" (a field spelled differently in the
  // tree), and mounting prefixes the rest.
  using Check = std::function<bool(const T&, std::string*)>;

  Table& add(KeyInfo info, std::function<Json(const T&)> get,
             std::function<void(T&, const Json&)> set) {
    keys_.push_back(Key<T>{std::move(info), std::move(get), std::move(set)});
    return *this;
  }
  Table& number(std::string name, double T::*field, std::string unit, double lo, double hi,
                std::string description, bool lo_open = false, bool hi_open = false) {
    KeyInfo k{std::move(name), Kind::number, std::move(unit), lo, hi, lo_open, hi_open, {},
              std::move(description)};
    return add(std::move(k), [field](const T& t) { return Json(t.*field); },
               [field](T& t, const Json& v) { t.*field = v.get<double>(); });
  }
  Table& integer(std::string name, int T::*field, std::string unit, double lo, double hi,
                 std::string description) {
    KeyInfo k{std::move(name), Kind::integer, std::move(unit), lo, hi, false, false, {},
              std::move(description)};
    return add(std::move(k), [field](const T& t) { return Json(t.*field); },
               [field](T& t, const Json& v) { t.*field = v.get<int>(); });
  }
  Table& text(std::string name, std::string T::*field, std::string description) {
    KeyInfo k{std::move(name), Kind::text, "", -kUnbounded, kUnbounded, false, false, {},
              std::move(description)};
    return add(std::move(k), [field](const T& t) { return Json(t.*field); },
               [field](T& t, const Json& v) { t.*field = v.get<std::string>(); });
  }
  Table& boolean(std::string name, bool T::*field, std::string description) {
    KeyInfo k{std::move(name), Kind::boolean, "", -kUnbounded, kUnbounded, false, false, {},
              std::move(description)};
    return add(std::move(k), [field](const T& t) { return Json(t.*field); },
               [field](T& t, const Json& v) { t.*field = v.get<bool>(); });
  }
  Table& vector3(std::string name, Eigen::Vector3d T::*field, std::string unit, double lo,
                 double hi, std::string description) {
    KeyInfo k{std::move(name), Kind::vector3, std::move(unit), lo, hi, false, false, {},
              std::move(description)};
    return add(
        std::move(k),
        [field](const T& t) {
          const Eigen::Vector3d& v = t.*field;
          return Json::array({v.x(), v.y(), v.z()});
        },
        [field](T& t, const Json& v) {
          t.*field = Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
        });
  }
  Table& numbers(std::string name, std::vector<double> T::*field, std::string unit, double lo,
                 double hi, std::string description, std::size_t entries = 0,
                 bool lo_open = false, bool hi_open = false) {
    KeyInfo k{std::move(name), Kind::numbers, std::move(unit), lo, hi, lo_open, hi_open, {},
              std::move(description), entries};
    return add(std::move(k), [field](const T& t) { return Json(t.*field); },
               [field](T& t, const Json& v) { t.*field = v.get<std::vector<double>>(); });
  }
  // An enum (or any type with a text form): `to` gives its name, `from` sets it from one of
  // `choices` (the only values it is called with).
  template <class E>
  Table& choice(std::string name, E T::*field, std::vector<std::string> choices,
                std::function<std::string(E)> to, std::function<E(const std::string&)> from,
                std::string description) {
    KeyInfo k{std::move(name), Kind::choice, "", -kUnbounded, kUnbounded, false, false,
              std::move(choices), std::move(description)};
    return add(std::move(k), [field, to](const T& t) { return Json(to(t.*field)); },
               [field, from](T& t, const Json& v) { t.*field = from(v.get<std::string>()); });
  }

  Table& check(Check check, std::vector<std::pair<std::string, std::string>> renames = {}) {
    checks_.push_back(CheckEntry{std::move(check), std::move(renames)});
    return *this;
  }

  // Every key and check of `sub` on the member `field`, its names under `prefix` ("" keeps
  // them at this level). The sub-table's checks run before this table's later ones.
  template <class S>
  Table& mount(const std::string& prefix, S T::*field, const Table<S>& sub) {
    const std::string dot = prefix.empty() ? "" : prefix + ".";
    for (const auto& key : sub.keys()) {
      KeyInfo info = key.info;
      info.name = dot + info.name;
      auto get = key.get;
      auto set = key.set;
      add(std::move(info), [field, get](const T& t) { return get(t.*field); },
          [field, set](T& t, const Json& v) { set(t.*field, v); });
    }
    for (const auto& c : sub.checks()) {
      auto fn = c.fn;
      auto renames = c.renames;
      checks_.push_back(CheckEntry{
          [field, fn, renames, dot](const T& t, std::string* why) {
            if (fn(t.*field, why)) return true;
            if (why) *why = dot + rename(*why, renames);
            return false;
          },
          {}});
    }
    return *this;
  }

  const std::vector<Key<T>>& keys() const { return keys_; }
  const Key<T>* find(const std::string& name) const {
    for (const auto& k : keys_) {
      if (k.info.name == name) return &k;
    }
    return nullptr;
  }

  // Sets every value (unknown keys, wrong types and out-of-range values refused with the
  // dotted key), then runs the checks. *target is changed only when all of it succeeds.
  bool apply(const Values& values, T* target, std::string* why) const {
    T t = *target;
    for (const auto& [name, value] : values) {
      const Key<T>* key = find(name);
      std::string reason;
      if (key == nullptr) return fail(why, name + ": unknown key" + suggestion(name));
      if (!key->info.check(value, &reason)) return fail(why, name + ": " + reason);
      key->set(t, value);
    }
    if (!validate(t, why)) return false;
    *target = std::move(t);
    return true;
  }
  bool validate(const T& t, std::string* why) const {
    for (const auto& c : checks_) {
      std::string reason;
      if (!c.fn(t, &reason)) return fail(why, rename(reason, c.renames));
    }
    return true;
  }

  // The whole tree of `t`, nested by the dots, in table order.
  Json to_tree(const T& t) const {
    Json tree = Json::object();
    for (const auto& k : keys_) insert(&tree, k.info.name, k.get(t));
    return tree;
  }
  // Dotted key -> value, every key.
  Values to_values(const T& t) const {
    Values out;
    for (const auto& k : keys_) out.emplace_back(k.info.name, k.get(t));
    return out;
  }

  struct CheckEntry {
    Check fn;
    std::vector<std::pair<std::string, std::string>> renames;
  };
  const std::vector<CheckEntry>& checks() const { return checks_; }

 private:
  static bool fail(std::string* why, const std::string& message) {
    if (why) *why = message;
    return false;
  }
  static std::string rename(const std::string& message,
                            const std::vector<std::pair<std::string, std::string>>& renames) {
    for (const auto& [from, to] : renames) {
      if (message.compare(0, from.size(), from) == 0) return to + message.substr(from.size());
    }
    return message;
  }
  // " (did you mean 'planner.rho'?)" for a key whose last part names a known key's last part.
  std::string suggestion(const std::string& name) const {
    const auto last = name.substr(name.rfind('.') == std::string::npos ? 0 : name.rfind('.') + 1);
    for (const auto& k : keys_) {
      const auto dot = k.info.name.rfind('.');
      if (k.info.name.substr(dot == std::string::npos ? 0 : dot + 1) == last) {
        return " (did you mean '" + k.info.name + "'?)";
      }
    }
    return " (see `stoft config schema`)";
  }
  static void insert(Json* tree, const std::string& dotted, const Json& value) {
    Json* node = tree;
    std::size_t begin = 0;
    for (;;) {
      const std::size_t dot = dotted.find('.', begin);
      if (dot == std::string::npos) {
        (*node)[dotted.substr(begin)] = value;
        return;
      }
      node = &(*node)[dotted.substr(begin, dot - begin)];
      begin = dot + 1;
    }
  }

  std::vector<Key<T>> keys_;
  std::vector<CheckEntry> checks_;
};

// Applies a configuration document (a mapping, nested or dotted; an output whose "config" member
// holds it, as run.json; null for none) and then the --set KEY=VALUE texts onto *target (later
// sources win; a key set twice by --set is refused), then runs the table's checks. False with
// the dotted key in *why ("--set KEY: ..." for a --set); *target is then unchanged.
template <class T>
bool load_tree(const Table<T>& table, const Json& document, const std::vector<std::string>& sets,
               T* target, std::string* why) {
  auto refuse = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  Values merged;
  if (!document.is_null()) {
    // An output that records its configuration (a sweep's run.json, a command's JSON) holds
    // it under "config"; no tree has a key of that name.
    const bool record = document.is_object() && document.contains("config") &&
                        document.at("config").is_object();
    Values values;
    if (!flatten(record ? document.at("config") : document, &values, why)) return false;
    for (const auto& [key, value] : values) put_value(&merged, key, value);
  }
  std::vector<std::string> set_once;
  for (const auto& text : sets) {
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0) return refuse("--set: expected KEY=VALUE, got '" + text + "'");
    const std::string key = text.substr(0, eq);
    const Key<T>* k = table.find(key);
    if (k == nullptr) {
      std::string reason;
      T probe = *target;
      table.apply({{key, Json()}}, &probe, &reason);  // the unknown-key message with its hint
      return refuse("--set " + reason);
    }
    for (const auto& seen : set_once) {
      if (seen == key) return refuse("--set " + key + ": given twice");
    }
    set_once.push_back(key);
    Json value;
    std::string reason;
    if (!parse_text(k->info, text.substr(eq + 1), &value, &reason)) {
      return refuse("--set " + key + ": " + reason);
    }
    put_value(&merged, key, value);
  }
  return table.apply(merged, target, why);
}

// `stoft config schema`'s rows of a table: name, type, unit, default, range, description.
template <class T>
std::vector<std::vector<std::string>> describe(const Table<T>& table, const T& defaults) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& k : table.keys()) {
    std::string type(to_string(k.info.kind));
    if (k.info.kind == Kind::numbers && k.info.entries > 0) {
      type += '[';
      type += std::to_string(k.info.entries);
      type += ']';
    }
    rows.push_back({k.info.name, type, k.info.unit,
                    value_text(k.get(defaults)), k.info.range_text(), k.info.description});
  }
  return rows;
}

}  // namespace stoft::config
