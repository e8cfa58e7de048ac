// The smallest firmware that flies one formation vehicle: one fnode::VehicleNode on the
// board's CAN port, one control period per SysTick interrupt, WFI in between.
// Everything is a static object; every failure is a value (read g_status with a
// debugger).
#include <cstdint>

#include "app.hpp"
#include "boards/board.hpp"
#include "hal/can_port.hpp"
#include "node/vehicle_node.hpp"
#include "node_config.hpp"

namespace {

struct Status {
  hal::CanStatus can{hal::CanStatus::not_ready};
  bool tick_started{false};
  std::uint32_t periods{0};
  std::uint32_t missed{0};
};

Status g_status{};
app::ParkedSensor g_sensor{fx::Pos::from_raw(0), fx::Pos::from_raw(0)};
app::RecordingActuator g_actuator{};
app::SysTickTick g_tick{};
fnode::VehicleNode g_node{app::kNodeConfig, board::can_port(), g_sensor, g_actuator};

}  // namespace

int main() {
  g_status.can = board::can_start();  // a bus that does not come up: the node runs on
  static_cast<void>(g_node.announce());
  g_status.tick_started = g_tick.start(board::core_hz(), 1'000'000u / app::kNodeConfig.controller.rate_hz);
  if (!g_status.tick_started) return 2;
  for (;;) {
    hal::Tick t{};
    if (g_tick.wait(t) != hal::TickStatus::new_period) return 3;
    g_sensor.set_tick(t.number);
    static_cast<void>(g_node.step(t));
    ++g_status.periods;
    g_status.missed += t.missed;
  }
}
