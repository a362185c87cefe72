#include "stoft/reports/atomic_output.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace stoft::reports {
namespace {

// "<folder>/.stoft-tmp-<pid>-<n>-<name>": hidden, beside the target, unique within the process
// and across processes writing the same folder, and ending like the target (an encoder picks
// its format by the extension).
std::string temporary_name(const std::string& path) {
  static int counter = 0;
  const std::filesystem::path target(path);
  const std::string name = ".stoft-tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(++counter) + "-" + target.filename().string();
  return (target.parent_path() / name).string();
}

}  // namespace

AtomicFiles::~AtomicFiles() { discard(); }

void AtomicFiles::discard() {
  for (const auto& e : entries_) {
    if (e->stream.is_open()) e->stream.close();
    if (!e->temporary.empty()) std::remove(e->temporary.c_str());
  }
  entries_.clear();
}

std::ostream* AtomicFiles::open(const std::string& path, std::string* why) {
  if (path.empty() || std::filesystem::path(path).filename().empty()) {
    *why = "cannot write '" + path + "': not a file name";
    return nullptr;
  }
  auto e = std::make_unique<Entry>();
  e->path = path;
  e->temporary = temporary_name(path);
  e->stream.open(e->temporary, std::ios::binary | std::ios::trunc);
  if (!e->stream) {
    *why = "cannot write '" + path + "': " + std::strerror(errno);
    return nullptr;
  }
  entries_.push_back(std::move(e));
  return &entries_.back()->stream;
}

std::string AtomicFiles::reserve(const std::string& path) {
  auto e = std::make_unique<Entry>();
  e->path = path;
  e->temporary = temporary_name(path);
  e->reserved = true;
  entries_.push_back(std::move(e));
  return entries_.back()->temporary;
}

bool AtomicFiles::stage(const std::string& path, const std::string& text, std::string* why) {
  std::ostream* out = open(path, why);
  if (out == nullptr) return false;
  Entry* e = entries_.back().get();
  *out << text;
  e->stream.close();
  if (!e->stream) {
    *why = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  return true;
}

bool AtomicFiles::commit(std::string* why) {
  for (const auto& e : entries_) {
    if (e->reserved) continue;
    if (e->stream.is_open()) e->stream.close();
    if (!e->stream) {
      *why = "cannot write '" + e->path + "'";
      discard();
      return false;
    }
  }
  // A target that cannot take a file fails the set before anything is renamed.
  for (const auto& e : entries_) {
    std::error_code ec;
    if (std::filesystem::is_directory(e->path, ec)) {
      *why = "cannot write '" + e->path + "': it is a folder";
      discard();
      return false;
    }
  }
  for (const auto& e : entries_) {
    std::error_code ec;
    if (e->reserved && !std::filesystem::exists(e->temporary, ec)) {
      e->temporary.clear();
      continue;
    }
    if (std::rename(e->temporary.c_str(), e->path.c_str()) != 0) {
      *why = "cannot write '" + e->path + "': " + std::strerror(errno);
      discard();
      return false;
    }
    e->temporary.clear();
  }
  entries_.clear();
  return true;
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  for (const std::string& dir : made_) std::filesystem::remove(dir, ec);  // only if empty
}

bool OutputFolder::create(const std::string& dir, std::string* why) {
  std::error_code ec;
  std::vector<std::string> missing;
  for (std::filesystem::path p(dir); !p.empty() && !std::filesystem::exists(p, ec);
       p = p.parent_path()) {
    missing.push_back(p.string());
    if (p == p.parent_path()) break;
  }
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    *why = "cannot create '" + dir + "': " + ec.message();
    return false;
  }
  made_ = std::move(missing);
  return true;
}

bool can_create(const std::string& path, std::string* why) {
  const std::filesystem::path target(path);
  std::error_code ec;
  if (path.empty() || target.filename().empty() || std::filesystem::is_directory(target, ec)) {
    *why = "cannot write '" + path + "': not a file name";
    return false;
  }
  const std::filesystem::path folder = target.parent_path().empty() ? "." : target.parent_path();
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    *why = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  return true;
}

bool write_file_atomically(const std::string& path, const std::string& text, std::string* why) {
  AtomicFiles files;
  return files.stage(path, text, why) && files.commit(why);
}

}  // namespace stoft::reports
