// Declarations of the generated golden sets (golden_<group>.cpp, written by
// formation_golden_gen from the host build of the same firmware sources).
#pragma once

#include <cstddef>

#include "golden/golden.hpp"

namespace golden::generated {
extern const Set kFixedSets[];
extern const std::size_t kFixedSetCount;
extern const Set kControlSets[];
extern const std::size_t kControlSetCount;
extern const Set kNodeSets[];
extern const std::size_t kNodeSetCount;
extern const Set kAutopilotSets[];
extern const std::size_t kAutopilotSetCount;
}  // namespace golden::generated
