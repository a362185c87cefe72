// Mutated problem files (JSON and YAML), number and vector flags and kick-log CSVs through the
// readers the CLI uses. Each input is either accepted with finite values or refused with one
// line; nothing may throw.

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz.h"
#include "stoft/reports/problem_io.h"
#include "stoft/planners/kick_log.h"
#include "stoft/planners/stoft.h"

namespace stoft::fuzz {
namespace {

// Fragments an attacker or a careless user puts in a file: aliases that recurse or multiply,
// numbers beyond range, keys given twice, deep nesting, control characters, odd scalars.
const char* const kFragments[] = {
    "1e309", "-1e309", "1e-400", "-9223372036854775808", "9223372036854775807",
    "18446744073709551616", "4.9e-324", ".nan", ".inf", "-.inf", "NaN", "Infinity", "null", "~",
    "&a [*a]", "*a", "&x", "!!binary AAAA", "{", "}", "[", "]", ",", ":", "\n", "\r\n", "\t",
    "\"\n\"", "'", "\"", "\\u0000", "#", "- ", "? ", "&b [1, 2, 3]", "[*b, *b, *b, *b]",
    "rho: 1\nrho: 2\n", "\"rho\": 1, \"rho\": 2", "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
    "kick_pos", "limits", "samples_per_piece", "0x10", "+-1", "1_000", "1e", ".", "-",
    "\xff\xfe", "true", "yes", "other_leg", "[]", "{}", "0", "-0", "1e308", "2",
};

std::string bomb() {
  // Nine levels of ten references each: 1e9 nodes when expanded.
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    const std::string prev = std::string("*a").append(std::to_string(i - 1));
    const std::string name = std::to_string(i);
    text.append("a").append(name).append(": &a").append(name).append(" [");
    for (int k = 0; k < 10; ++k) text.append(k ? ", " : "").append(prev);
    text.append("]\n");
  }
  return text;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng_() % n); }
  bool chance(double p) { return static_cast<double>(rng_() >> 11) * 0x1.0p-53 < p; }
  std::string mutate(std::string text) {
    const int edits = 1 + static_cast<int>(below(4));
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = below(text.size() + 1);
      switch (below(5)) {
        case 0: text.insert(at, kFragments[below(std::size(kFragments))]); break;
        case 1:
          if (at < text.size()) text.erase(at, 1 + below(8));
          break;
        case 2:
          if (at < text.size()) text[at] = static_cast<char>(rng_() & 0xff);
          break;
        case 3: {  // a number replaced by a fragment
          const std::size_t digit = text.find_first_of("0123456789", at);
          if (digit != std::string::npos) {
            const std::size_t end = text.find_first_not_of("0123456789.e-+", digit);
            text.replace(digit, (end == std::string::npos ? text.size() : end) - digit,
                         kFragments[below(std::size(kFragments))]);
          }
          break;
        }
        default: {  // a stretch duplicated (repeated keys, deeper nesting)
          const std::size_t len = below(40);
          if (at < text.size()) text.insert(at, text.substr(at, len));
        }
      }
    }
    return text;
  }

 private:
  std::mt19937_64 rng_;
};

// One line, not empty, no library exception text.
bool good_message(const std::string& why) {
  return !why.empty() && why.find('\n') == std::string::npos &&
         why.find('\r') == std::string::npos && why.find("json.exception") == std::string::npos &&
         why.find("yaml-cpp") == std::string::npos;
}

std::string to_yaml(const nlohmann::json& j, int indent = 0) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  std::string out;
  if (j.is_object()) {
    for (const auto& item : j.items()) {
      if (item.value().is_object()) {
        out += pad + item.key() + ":\n" + to_yaml(item.value(), indent + 2);
      } else {
        out += pad + item.key() + ": " + item.value().dump() + "\n";
      }
    }
  }
  return out;
}

bool finite_spec(const planners::SwingSpec& s) {
  bool ok = s.via.allFinite() && s.via_velocity.allFinite() && s.start.p.allFinite() &&
            s.start.v.allFinite() && s.start.a.allFinite() && s.end.p.allFinite() &&
            s.end.v.allFinite() && s.end.a.allFinite() && s.hip_center.allFinite() &&
            std::isfinite(s.limits.v_max) && std::isfinite(s.limits.a_max) &&
            std::isfinite(s.limits.t_max) && std::isfinite(s.rho) &&
            std::isfinite(s.foot_radius) && std::isfinite(s.workspace_radius) &&
            !std::isnan(s.floor_height) && std::isfinite(s.penalty_smoothing) &&
            std::isfinite(s.penalty_growth);
  for (const auto& c : s.other_leg) ok = ok && c.a.allFinite() && c.b.allFinite() && std::isfinite(c.radius);
  return ok;
}

}  // namespace

ParserFuzzCounts fuzz_parsers(const ParserFuzzOptions& options) {
  ParserFuzzCounts counts;
  Mutator m(options.seed);
  auto note = [&](const std::string& what, const std::string& input) {
    if (static_cast<int>(counts.examples.size()) >= options.keep_examples) return;
    counts.examples.push_back(what + ": " + nlohmann::json(input).dump(-1, ' ', false,
                                                           nlohmann::json::error_handler_t::replace));
  };
  const nlohmann::json base = reports::problem_to_json(planners::default_kick_spec());
  const std::string json_text = base.dump(1);
  const std::string yaml_text = to_yaml(base);
  std::vector<planners::KickLog> logs;
  planners::SyntheticKickOptions synthetic;
  synthetic.kicks = 3;
  std::string why;
  planners::synthetic_kick_logs(synthetic, &logs, &why);
  const std::string csv_text = planners::kick_logs_csv(logs);

  for (long k = 0; k < options.count; ++k) {
    // A problem file: JSON or YAML, mutated; now and then an alias bomb or a self-reference.
    {
      const bool yaml = m.chance(0.5);
      std::string text = m.mutate(yaml ? yaml_text : json_text);
      if (yaml && m.chance(0.005)) text = m.chance(0.5) ? bomb() : "x: &x [*x]\n";
      const std::string path = options.scratch_dir + (yaml ? "/fuzz.yaml" : "/fuzz.json");
      {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out << text;
      }
      ++counts.problem_files;
      try {
        nlohmann::json doc;
        planners::SwingSpec spec;
        std::string reason;
        const bool accepted = reports::read_document(path, &doc, &reason) &&
                              reports::spec_from_document(doc, &spec, &reason);
        if (!accepted) {
          ++counts.refused_files;
          if (!good_message(reason)) {
            ++counts.bad_messages;
            note("bad refusal '" + reason + "'", text);
          }
        } else if (!finite_spec(spec)) {
          ++counts.non_finite_accepted;
          note("non-finite value accepted", text);
        }
      } catch (...) {
        ++counts.exceptions;
        note("problem reader threw", text);
      }
    }
    // A number and a vector flag.
    {
      const std::string text = m.mutate(m.chance(0.5) ? "3.5" : "0.1,-0.05,-0.6");
      ++counts.numbers;
      try {
        double x = 0.0;
        Eigen::Vector3d v;
        const bool number = reports::parse_finite(text, &x);
        const bool vector = reports::parse_vector3(text, &v);
        if (!number && !vector) ++counts.refused_numbers;
        if ((number && !std::isfinite(x)) || (vector && !v.allFinite())) {
          ++counts.non_finite_accepted;
          note("non-finite flag value accepted", text);
        }
      } catch (...) {
        ++counts.exceptions;
        note("number parser threw", text);
      }
    }
    // A kick-log CSV.
    {
      const std::string text = m.mutate(csv_text);
      ++counts.kick_logs;
      try {
        std::vector<planners::KickLog> parsed;
        std::string reason;
        if (!planners::parse_kick_logs(text, &parsed, &reason)) {
          ++counts.refused_kick_logs;
          if (!good_message(reason)) {
            ++counts.bad_messages;
            note("bad kick-log refusal '" + reason + "'", text);
          }
        } else {
          for (const auto& log : parsed) {
            bool finite = log.foot_velocity.allFinite() && log.ball_velocity_in.allFinite() &&
                          log.ball_velocity_out.allFinite();
            for (const auto& s : log.track) finite = finite && std::isfinite(s.t) && s.p.allFinite();
            if (!finite) {
              ++counts.non_finite_accepted;
              note("non-finite kick log accepted", text);
              break;
            }
          }
        }
      } catch (...) {
        ++counts.exceptions;
        note("kick-log parser threw", text);
      }
    }
  }
  return counts;
}

}  // namespace stoft::fuzz
