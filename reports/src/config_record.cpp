#include "stoft/reports/config_record.h"

#include <filesystem>

namespace stoft::reports {

std::string config_text(const config::Json& tree) { return tree.dump(2) + "\n"; }

std::string config_sidecar(const std::string& file) { return file + ".config.json"; }

std::string configuration_line(const std::string& record, const std::string& rerun) {
  const std::string name = std::filesystem::path(record).filename().string();
  return "Configuration: `" + name + "` beside this report holds the full effective "
         "configuration (defaults included, flags applied); `" + rerun + " --config " + record +
         "` reruns it.";
}

}  // namespace stoft::reports
