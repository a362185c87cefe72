#pragma once
// Helpers shared by the MJCF generators of sim/ (scene.cpp, biped.cpp). Internal header.

#include <sstream>
#include <string>

#include <Eigen/Core>

#include "stoft/model/fail.h"

namespace stoft::sim::mjcf {

// validate() style refusals: stoft::fail (model/fail.h).
using stoft::fail;

// Shortest round-trip text of a double, so the MJCF reproduces its source bit for bit.
inline std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

inline std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

}  // namespace stoft::sim::mjcf
