#include "command_support.h"

#include "stoft/reports/atomic_output.h"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

namespace stoft::cli {

// The libraries this command calls (stoft/reports/...).
using namespace stoft::reports;

int refuse_field(const std::string& field, const std::string& reason) {
  std::string line = field + ": " + reason;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::cerr << "stoft: " << line << '\n';
  return 2;
}

bool given(const CLI::Option* option) { return option != nullptr && option->count() > 0; }

bool Flag::given() const { return cli::given(option); }

std::string Flag::name() const { return option->get_name(); }

Flag& add_flag(CLI::App* app, Flag& flag, const std::string& name, const std::string& type,
               const std::string& help) {
  flag.option = app->add_option(name, flag.value, help)->type_name(type);
  return flag;
}

int bounded_integer(const CLI::Option* option, const std::string& text, int lo, int hi) {
  int x = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (ec != std::errc() || ptr != end || text.empty() || x < lo || x > hi) {
    throw Refusal{option->get_name() + ": expected an integer in [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "], got '" + text + "'"};
  }
  return x;
}

void write_text(const CLI::Option* option, const std::string& path, const std::string& text) {
  write_texts(option, {{path, text}});
}

void write_texts(const CLI::Option* option,
                 const std::vector<std::pair<std::string, std::string>>& files) {
  AtomicFiles staged;
  std::string why;
  for (const auto& [path, text] : files) {
    if (!staged.stage(path, text, &why)) throw Refusal{option->get_name() + ": " + why};
  }
  if (!staged.commit(&why)) throw Refusal{option->get_name() + ": " + why};
}

std::string read_text(const CLI::Option* option, const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    throw Refusal{option->get_name() + ": cannot read '" + path + "': " + std::strerror(errno)};
  }
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace stoft::cli
