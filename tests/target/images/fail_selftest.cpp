// Negative test of the harness: this image's main returns 2, so its ctest must fail
// (registered with WILL_FAIL: it passes only if the runner reports the failure).
#include "target.hpp"

int main() {
  target::write("fail_selftest: returning 2 on purpose\n");
  return 2;
}
