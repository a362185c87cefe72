#include "stoft/model/assets.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

namespace stoft::model {
namespace {

std::string& asset_root_override() {
  static std::string root;
  return root;
}

// <exe>/../share/stoft from /proc/self/exe (Linux); "share/stoft" of the working directory when
// the executable cannot be read.
std::string beside_executable() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return "share/stoft";
  return (exe.parent_path().parent_path() / "share" / "stoft").lexically_normal().string();
}

}  // namespace

void set_asset_root(const std::string& root) { asset_root_override() = root; }

std::string asset_root() {
  const std::string& root = asset_root_override();
  if (!root.empty()) return root;
  static const std::string fallback = beside_executable();
  return fallback;
}

std::string asset_path(const std::string& relative) {
  return (std::filesystem::path(asset_root()) / relative).lexically_normal().string();
}

}  // namespace stoft::model
