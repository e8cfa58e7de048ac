// Deliberately allocating functions, built as a separate archive like the core, for
// the no-allocation trap's negative tests.
#pragma once

namespace noalloc_probe {
void call_malloc();
void call_calloc();
void call_new();
void call_new_array();
}  // namespace noalloc_probe
