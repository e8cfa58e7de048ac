// The golden groups known to the host tools; one generated source and one target image
// per group. A new group: an ops_<name>.hpp, a line here, a line in CMakeLists.txt.
#pragma once

#include <string>

#include "golden/golden.hpp"
#include "golden/ops_fixed.hpp"

namespace golden::gen {

inline const Group* find_group(const std::string& name) {
  if (name == "fixed") return &kFixedGroup;
  return nullptr;
}

}  // namespace golden::gen
