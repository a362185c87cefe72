#include "stoft/reports/paper_report.h"

#include <chrono>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "paper_report_parts.h"
#include "stoft/reports/command_config.h"
#include "stoft/reports/comparison_report.h"
#include "stoft/reports/config_record.h"

namespace stoft::reports {

bool PaperReportOptions::validate(std::string* why) const {
  if (out.empty()) {
    *why = "--out: must name a folder";
    return false;
  }
  if (jobs < 1 || jobs > 256) {
    *why = "--jobs: expected an integer in [1, 256], got " + std::to_string(jobs);
    return false;
  }
  return true;
}

namespace paper {

std::string fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

Row row(std::string claim, std::string paper, double value, std::string unit, std::string ours,
        bool ok, std::string why) {
  Row r;
  r.claim = std::move(claim);
  r.paper = std::move(paper);
  r.value = value;
  r.unit = std::move(unit);
  r.ours = std::move(ours);
  r.as_good = ok && std::isfinite(value);
  r.why = std::move(why);
  return r;
}

Row extra_row(std::string claim, std::string paper, double value, std::string unit, std::string ours,
              std::string why) {
  Row r = row(std::move(claim), std::move(paper), value, std::move(unit), std::move(ours), false,
              std::move(why));
  r.comparable = false;
  return r;
}

namespace {

std::string verdict(const Row& r) {
  if (!r.comparable) return "n/a";
  return r.as_good ? "yes" : "**no**";
}

// Table cells hold no line breaks or pipes.
std::string cell(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
    if (c == '|') c = '/';
  }
  return text;
}

std::string markdown(const Context& c, const std::vector<Experiment>& experiments, double elapsed_s) {
  const MachineInfo machine = machine_info();
  const auto load = load_average();
  std::ostringstream md;
  md << "# The paper's experiments, regenerated\n\n"
     << "Every experiment of the STOFT paper (`paper/stoft-paper.tex`; figures, sections and line "
        "numbers below refer to it) run by this toolkit, the paper's number beside ours. The robot "
        "is the PEARL-like biped in MuJoCo 2.2 unless the row says the floating-foot lab. "
        "\"At least as good?\" is **no** where ours falls short of the paper, with the reason; "
        "n/a where the paper gives no number to hold ours against.\n\n"
     << "Regenerate: `stoft report paper --out " << c.options.out << (c.options.quick ? " --quick" : "")
     << " --jobs " << c.options.jobs << "`" << (c.options.quick ? " (the reduced CI study)" : "")
     << ". Each experiment's own command is under its title; the sub-folders are exactly what "
        "those commands write.\n\n"
     << configuration_line(c.dir + kConfigFile, "stoft report paper") << "\n\n"
     << "Machine: " << machine.cpu_model << ", " << machine.cores << " cores, load average "
     << fixed(load[0], 2) << " at the end; the paper's is an Intel Core i7-12700H (l. 552). "
     << "Wall time of this run: " << fixed(elapsed_s, 0) << " s. Date: " << utc_now() << ".\n\n";
  md << "## Summary\n\n| experiment | claim | paper | ours | at least as good? |\n|---|---|---|---|---|\n";
  for (const Experiment& e : experiments) {
    for (const Row& r : e.rows) {
      md << "| [" << cell(e.title) << "](#" << e.id << ") | " << cell(r.claim) << " | "
         << cell(r.paper) << " | " << cell(r.ours) << " | " << verdict(r) << " |\n";
    }
  }
  md << "\n";
  for (const Experiment& e : experiments) {
    md << "<a id=\"" << e.id << "\"></a>\n## " << e.title << "\n\n"
       << "The paper: " << e.paper << "\n\n" << e.text << "\n\n";
    for (const std::string& command : e.commands) md << "    " << command << "\n";
    md << "\n| claim | paper | ours | value | at least as good? | why |\n"
       << "|---|---|---|---:|---|---|\n";
    for (const Row& r : e.rows) {
      md << "| " << cell(r.claim) << " | " << cell(r.paper) << " | " << cell(r.ours) << " | "
         << fixed(r.value, 4) << " " << r.unit << " | " << verdict(r) << " | " << cell(r.why)
         << " |\n";
    }
    md << "\n";
    for (const Figure& f : e.figures) {
      md << "![" << cell(f.caption) << "](" << f.file << ")\n\n*" << f.caption << "*\n\n";
    }
  }
  return md.str();
}

// The rows as data, for scripts and the report's test.
nlohmann::ordered_json results_json(const std::vector<Experiment>& experiments, bool quick) {
  nlohmann::ordered_json j;
  j["quick"] = quick;
  j["experiments"] = nlohmann::ordered_json::array();
  for (const Experiment& e : experiments) {
    nlohmann::ordered_json x;
    x["id"] = e.id;
    x["title"] = e.title;
    x["commands"] = e.commands;
    x["rows"] = nlohmann::ordered_json::array();
    for (const Row& r : e.rows) {
      x["rows"].push_back({{"claim", r.claim},
                           {"paper", r.paper},
                           {"value", std::isfinite(r.value) ? nlohmann::ordered_json(r.value)
                                                            : nlohmann::ordered_json(nullptr)},
                           {"unit", r.unit},
                           {"ours", r.ours},
                           {"verdict", r.comparable ? (r.as_good ? "yes" : "no") : "n/a"},
                           {"why", r.why}});
    }
    x["figures"] = nlohmann::ordered_json::array();
    for (const Figure& f : e.figures) x["figures"].push_back({{"file", f.file}, {"caption", f.caption}});
    j["experiments"].push_back(x);
  }
  return j;
}

}  // namespace
}  // namespace paper

int write_paper_report(const PaperReportOptions& options, std::ostream& progress, std::string* why) {
  if (!options.validate(why)) return 2;
  OutputFolder folder;
  if (!folder.create(options.out, why)) {
    *why = "--out: " + *why;
    return 2;
  }
  folder.keep();  // the sub-reports write their folders as they finish
  AtomicFiles files;
  paper::Context c;
  c.options = options;
  c.dir = options.out + (options.out.back() == '/' ? "" : "/");
  c.progress = &progress;
  c.files = &files;

  using Step = bool (*)(paper::Context&, std::vector<paper::Experiment>*, std::string*);
  const std::pair<const char*, Step> steps[] = {
      {"trajectory shape", paper::trajectory_shape}, {"robot kicks", paper::robot_kicks},
      {"accuracy", paper::accuracy},                 {"planning time", paper::planning_time},
      {"solver comparison", paper::solver_comparison}, {"calibration", paper::calibration},
  };
  const auto begin = std::chrono::steady_clock::now();
  std::vector<paper::Experiment> experiments;
  for (const auto& [name, step] : steps) {
    const auto start = std::chrono::steady_clock::now();
    if (!step(c, &experiments, why)) {
      *why = std::string(name) + ": " + *why;
      return 1;
    }
    progress << "paper: " << name << " done in "
             << paper::fixed(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0)
             << " s\n";
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const config::Json tree = paper_report_schema().to_tree(PaperReportConfig{options});
  if (!files.stage(c.dir + "report.md", paper::markdown(c, experiments, elapsed), why) ||
      !files.stage(c.dir + kConfigFile, config_text(tree), why) ||
      !files.stage(c.dir + "results.json",
                   paper::results_json(experiments, options.quick).dump(2) + "\n", why) ||
      !files.commit(why)) {
    *why = "--out: " + *why;
    return 2;
  }
  progress << "paper: report " << c.dir << "report.md\n";
  return 0;
}

}  // namespace stoft::reports
