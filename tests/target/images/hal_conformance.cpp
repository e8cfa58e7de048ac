// The HAL conformance checks (hal/conformance, docs/porting.md) on the target CPU in
// QEMU: two FakeBus ports must pass check_can_port_pair, built with the firmware flags
// for this CPU. A board port runs the same call on its own controllers (or a controller
// and a bus adapter) with a settle function that waits for the bus.
#include "hal/conformance/conformance.hpp"
#include "hal/fake/fake_bus.hpp"
#include "target.hpp"

namespace {
using Bus = hal::fake::FakeBus<2, 16, 32, 8>;
Bus g_bus;
void step(void* ctx) noexcept { static_cast<Bus*>(ctx)->step(); }
}  // namespace

int main() {
  const hal::conformance::Result r = hal::conformance::check_can_port_pair(g_bus.port(0), g_bus.port(1), step, &g_bus);
  target::write("hal_conformance: checks ");
  target::write_u(r.checks);
  target::write(" failures ");
  target::write_u(r.failures);
  target::write("\n");
  if (!r.ok()) {
    target::write("hal_conformance: first failure: ");
    target::write(r.first_failure != nullptr ? r.first_failure : "(no checks ran)");
    target::write("\n");
    return 1;
  }
  return 0;
}
