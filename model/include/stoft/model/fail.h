#pragma once
// The refusal idiom of every validate() and loader in the library layers: name the field and
// the reason in *why (when the caller asked for it) and return false.

#include <string>
#include <string_view>

namespace stoft {

inline bool fail(std::string* why, std::string_view message) {
  if (why) why->assign(message);
  return false;
}

}  // namespace stoft
