#pragma once
// What the parameterized backend suites share: a fixture whose parameter is a registry name, and
// test names for those parameters (registry names may hold characters a test name cannot, as
// in "nlopt-slsqp"; they become '_').

#include <gtest/gtest.h>

#include <cctype>
#include <string>

#include "stoft/solvers/options.h"

namespace stoft::solvers {

class NamedBackendTest : public ::testing::TestWithParam<std::string> {
 protected:
  // Default options for the backend under test.
  Options options() const {
    Options o;
    o.backend = GetParam();
    return o;
  }
};

inline std::string backend_test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param;
  for (char& c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0) c = '_';
  }
  return name;
}

}  // namespace stoft::solvers
