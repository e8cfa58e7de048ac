// See noalloc_probe.hpp. The pointers escape through a volatile global so the
// compiler cannot elide the allocation.
#include "noalloc_probe.hpp"

#include <cstdlib>

namespace {
void* volatile g_sink = nullptr;
}

namespace noalloc_probe {
void call_malloc() {
  g_sink = std::malloc(8);
  std::free(g_sink);
}
void call_calloc() {
  g_sink = std::calloc(2, 8);
  std::free(g_sink);
}
void call_new() {
  int* p = new int(42);
  g_sink = p;
  delete p;
}
void call_new_array() {
  int* p = new int[4]();
  g_sink = p;
  delete[] p;
}
}  // namespace noalloc_probe
