#include "stoft/sim/mujoco.h"

#include <array>
#include <cstring>

namespace stoft::sim {
namespace {

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};
using VfsPtr = std::unique_ptr<mjVFS, VfsDeleter>;

constexpr const char* kFileName = "scene.xml";

}  // namespace

ModelPtr compile_mjcf(const std::string& xml, std::string* why) {
  // MuJoCo's loader keeps process-wide state (see mujoco.h): one compile at a time, whoever
  // calls (the camera perception compiles its own scenes inside episodes).
  static std::mutex loader_mutex;
  const std::lock_guard<std::mutex> lock(loader_mutex);
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return ModelPtr();
  };
  VfsPtr vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kFileName, static_cast<int>(xml.size())) != 0) {
    return fail("cannot create the in-memory MJCF file");
  }
  const int index = mj_findFileVFS(vfs.get(), kFileName);
  if (index < 0) return fail("cannot find the in-memory MJCF file");
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());

  std::array<char, 1024> error{};
  ModelPtr model(mj_loadXML(kFileName, vfs.get(), error.data(), static_cast<int>(error.size())));
  if (!model) return fail(std::string("MJCF: ") + error.data());
  return model;
}

ModelPtr MjcfCompiler::compile(const std::string& xml, std::string* why) {
  const std::lock_guard<std::mutex> lock(mutex_);
  return compile_mjcf(xml, why);
}

DataPtr make_data(const mjModel& model) {
  DataPtr data(mj_makeData(&model));
  if (data) mj_resetData(&model, data.get());
  return data;
}

}  // namespace stoft::sim
