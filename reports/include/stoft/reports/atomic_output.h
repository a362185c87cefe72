#pragma once
// Outputs that appear whole or not at all: each file is written to a temporary name in its own
// folder (so the final rename stays on one file system and is atomic) and renamed onto its
// name only once every file of the set has been written. A set destroyed before commit()
// removes what it staged, so a refusal or a failed write leaves nothing behind.

#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace stoft::reports {

class AtomicFiles {
 public:
  AtomicFiles() = default;
  AtomicFiles(const AtomicFiles&) = delete;
  AtomicFiles& operator=(const AtomicFiles&) = delete;
  ~AtomicFiles();

  // Writes `text` to a temporary file beside `path`. False with *why ("cannot write
  // '<path>': <reason>") on failure; what was staged before stays staged.
  bool stage(const std::string& path, const std::string& text, std::string* why);

  // Opens a temporary file beside `path` for streaming; the stream stays valid until commit()
  // or destruction, and its write errors surface in commit(). Null with *why on failure.
  std::ostream* open(const std::string& path, std::string* why);

  // A temporary path beside `path` for a writer that opens files itself (an encoder); commit()
  // renames it when the writer created it and skips it when not.
  std::string reserve(const std::string& path);

  // Closes every stream, then renames every staged file onto its name. False with *why when a
  // stream failed or a rename did (the files not yet renamed are removed).
  bool commit(std::string* why);

 private:
  struct Entry {
    std::string path, temporary;
    std::ofstream stream;
    bool reserved = false;
  };
  std::vector<std::unique_ptr<Entry>> entries_;
  void discard();
};

// A folder for a set of outputs: create() makes it (and its parents) when missing, and unless
// keep() is called the destructor removes the folders it made, when still empty.
class OutputFolder {
 public:
  OutputFolder() = default;
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  ~OutputFolder();
  // False with *why ("cannot create '<dir>': <reason>").
  bool create(const std::string& dir, std::string* why);
  void keep() { made_.clear(); }

 private:
  std::vector<std::string> made_;  // innermost first
};

// Whether `path` could be created: its folder exists and is writable, and it is not a folder
// itself. Creates nothing, so a refusal after the check leaves the disk as it was.
bool can_create(const std::string& path, std::string* why);

// One file through AtomicFiles.
bool write_file_atomically(const std::string& path, const std::string& text, std::string* why);

}  // namespace stoft::reports
