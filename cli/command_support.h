#pragma once
// What the subcommands kept in their own files (calibrate, compare, ...) share: a refusal that
// carries a one-line message to the command's run(), where it becomes exit code 2, and text
// files read and written with the refusal naming the flag that gave the path.

#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace stoft::cli {

// Thrown inside a command's run() only, and caught there.
struct Refusal {
  std::string message;
};

// Prints "stoft: FIELD: REASON" on stderr as one line (newlines in an echoed value become
// spaces) and returns exit code 2, for the commands that refuse by returning.
int refuse_field(const std::string& field, const std::string& reason);

// The flag was given on the command line.
bool given(const CLI::Option* option);

// A string-valued flag: numbers are parsed by the command rather than by CLI11, so that every
// refusal names the flag in the same words and NaN/inf never slip through.
struct Flag {
  std::string value;
  CLI::Option* option = nullptr;
  bool given() const;
  std::string name() const;
};

// Registers `flag` on `app` as `name` with the type shown in --help; returns it.
Flag& add_flag(CLI::App* app, Flag& flag, const std::string& name, const std::string& type,
               const std::string& help);

// The whole text as an integer in [lo, hi]; otherwise throws
// Refusal{"<flag>: expected an integer in [lo, hi], got '<text>'"}.
int bounded_integer(const CLI::Option* option, const std::string& text, int lo, int hi);

// Whole-file text I/O; a failure throws Refusal{"<flag>: cannot write '<path>': <reason>"}.
// Writes go through cli/atomic_output.h: the file appears whole or not at all.
void write_text(const CLI::Option* option, const std::string& path, const std::string& text);
// Several files (path, text) that appear together or not at all.
void write_texts(const CLI::Option* option,
                 const std::vector<std::pair<std::string, std::string>>& files);
std::string read_text(const CLI::Option* option, const std::string& path);

}  // namespace stoft::cli
