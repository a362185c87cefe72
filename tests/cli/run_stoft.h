#pragma once
// Runs the built `stoft` binary the way a user does and captures what it printed.

#include <string>
#include <vector>

namespace stoft::testing {

struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
  int err_lines() const;
};

RunResult run_stoft(const std::vector<std::string>& args);

// A fresh directory for the calling test's files.
std::string test_dir();
// Writes `text` to test_dir()/name and returns the path.
std::string write_file(const std::string& name, const std::string& text);
std::string read_file(const std::string& path);

}  // namespace stoft::testing
