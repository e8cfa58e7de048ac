// Negative test of the no-heap rule: calling malloc reaches the BSP's _sbrk, which
// ends the image with status 3 (registered with WILL_FAIL). The symbol check does not
// scan this image.
#include <cstdlib>

#include "target.hpp"

int main() {
  target::write("heap_selftest: calling malloc on purpose\n");
  void* volatile p = std::malloc(16);
  target::write("heap_selftest: malloc returned, the heap trap did not fire\n");
  std::free(p);
  return 0;
}
