#pragma once
// Where the run-time assets are: the robot description (model/assets/pearl.urdf), the problem
// sets (datasets/) and the runtime's configurations (runtime/config/), laid out under one root
// as in the source tree. The root is, in this order, the one given to set_asset_root() (a
// program's --assets flag), or share/stoft beside the running executable's bin/ folder (the
// installed tree, and the build tree, where the build links share/stoft to the sources). No
// path is compiled in.

#include <string>

namespace stoft::model {

// Makes `root` the asset root of this process (an empty string goes back to the default).
// Call it at start-up, before any thread looks an asset up.
void set_asset_root(const std::string& root);

// The asset root: the one set, else <folder of the executable>/../share/stoft (whether or not
// it exists, so that a missing asset's error names where it was looked for).
std::string asset_root();

// asset_root() joined with a path relative to it, e.g. "datasets/kicks-200.json".
std::string asset_path(const std::string& relative);

}  // namespace stoft::model
