#pragma once
// Owning handles for MuJoCo's C objects (RAII: every mjModel, mjData and mjVFS this layer
// creates is released by its handle) and model compilation from an MJCF document in memory.

#include <memory>
#include <mutex>
#include <string>

#include <mujoco/mujoco.h>

namespace stoft::sim {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// Compiles an MJCF document held in a string (through a heap-allocated virtual file system:
// mjVFS is about 2 MB). Returns null and the compiler's message in *why on failure.
//
// MuJoCo 2.2's XML loader keeps the last parsed model process-wide (for mj_saveLastXML), so
// calls are serialized by a process-wide mutex inside; MjcfCompiler remains for the callers
// that hold one.
ModelPtr compile_mjcf(const std::string& xml, std::string* why);

// compile_mjcf behind a mutex: one per group of threads that compile (a sweep owns one).
class MjcfCompiler {
 public:
  ModelPtr compile(const std::string& xml, std::string* why);

 private:
  std::mutex mutex_;
};

// Data for `model`, reset to the model's initial state. Null only if MuJoCo cannot allocate.
DataPtr make_data(const mjModel& model);

}  // namespace stoft::sim
