// The formation CAN protocol: identifiers, frame layouts, counters, reference check.
// docs/protocol.md describes it; docs/formation.dbc lets standard tools decode it.
#pragma once

#include "protocol/bits.hpp"        // IWYU pragma: export
#include "protocol/ids.hpp"         // IWYU pragma: export
#include "protocol/messages.hpp"    // IWYU pragma: export
#include "protocol/reference.hpp"   // IWYU pragma: export
#include "protocol/seq_tracker.hpp" // IWYU pragma: export
