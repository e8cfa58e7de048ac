// Negative test of the image's no-heap rule (target.board_no_heap): this must not link,
// because the board links no _sbrk (stm32f405.ld, runtime.cpp).
#include <cstdlib>

extern "C" void board_main_returned(int);

int main() {
  void* volatile p = std::malloc(16);
  return p != nullptr ? 1 : 0;
}
