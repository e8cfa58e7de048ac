// PORT TEMPLATE: the composition root. Static objects, then start-up and the loop; the
// conformance checks first while bringing the port up (docs/porting.md, "Checking a
// port"). Call run() from the board's main().
#include <cstdint>

#include "hal/conformance/conformance.hpp"
#include "node/node_config.hpp"
#include "node/vehicle_node.hpp"
#include "port.hpp"

namespace myboard {

// TODO: the node configuration, from the host:
//   formation-node-config SCENARIO.toml --id N --name my_vehicle   (docs/board.md)
[[nodiscard]] fnode::NodeConfig node_config() noexcept;

namespace {
CanPortImpl g_can{};
PositionSensorImpl g_sensor{};
ActuatorImpl g_actuator{};
PeriodTickImpl g_tick{};
}  // namespace

/// Bring-up: the tick's contract, before the node runs. Returns the first failure or
/// nullptr. (The CAN checks need a second port on the bus: check_can_port_pair.)
const char* self_check() noexcept {
  const hal::conformance::Result r = hal::conformance::check_period_tick(g_tick, 3);
  return r.ok() ? nullptr : r.first_failure;
}

int run() noexcept {
  static fnode::VehicleNode node{node_config(), g_can, g_sensor, g_actuator};
  static_cast<void>(g_can.start());  // a bus that does not come up: the node runs on
  static_cast<void>(node.announce());
  if (!g_tick.start(1'000'000u / node_config().controller.rate_hz)) return 2;
  if (self_check() != nullptr) return 4;
  for (;;) {
    hal::Tick t{};
    if (g_tick.wait(t) != hal::TickStatus::new_period) return 3;
    static_cast<void>(node.step(t));
  }
}

fnode::NodeConfig node_config() noexcept {
  fnode::NodeConfig c{};  // TODO: paste the generated configuration here
  return c;
}

}  // namespace myboard
