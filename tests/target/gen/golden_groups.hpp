// The golden groups known to the host tools; one generated source and one target image
// per group. A new group: an ops_<name>.hpp, a line here, its name in
// FORMATION_GOLDEN_GROUPS (tests/target/gen/CMakeLists.txt, tests/target/CMakeLists.txt).
#pragma once

#include <string>

#include "golden/golden.hpp"
#include "golden/ops_control.hpp"
#include "golden/ops_fixed.hpp"
#include "golden/ops_node.hpp"
#if defined(GOLDEN_HAS_AUTOPILOT)
#include "golden/ops_autopilot.hpp"
#endif
#include "golden_drivers.hpp"

namespace golden::gen {

inline const Group* find_group(const std::string& name) {
  if (name == "fixed") return &kFixedGroup;
  if (name == "control") return &kControlGroup;
  if (name == "node") return &kNodeGroup;
#if defined(GOLDEN_HAS_AUTOPILOT)
  if (name == "autopilot") return &kAutopilotGroup;
#endif
  return nullptr;
}

}  // namespace golden::gen
