// The STM32G474 formation image (docs/board.md): one vehicle node on FDCAN1 (CAN FD
// controller, 500 kbit/s nominal / 2 Mbit/s data with bit-rate switching; the node's own
// frames are classical), its control period on TIM2 at the configured rate (100 Hz), WFI
// between periods. Every failure is a value in g_board_status (read it with a debugger).
#include <cstdint>

#include "board.hpp"
#include "board_config.hpp"
#include "hal/can_port.hpp"
#include "hal/stm32g4/fdcan.hpp"
#include "node/vehicle_node.hpp"

namespace {

struct BoardStatus {
  board::ClockStatus clock{board::ClockStatus::hse_timeout};
  hal::CanStatus can{hal::CanStatus::not_ready};
  bool tick_started{false};
  hal::TickStatus tick{hal::TickStatus::new_period};
  std::uint32_t periods{0};
  std::uint32_t missed{0};
};

BoardStatus g_board_status{};
hal::stm32g4::Mmio g_can_io{hal::stm32g4::fdcan::FDCAN1_BASE, hal::stm32g4::fdcan::SRAMCAN_BASE};
hal::stm32g4::Fdcan1 g_can{g_can_io};
board::ParkedSensor g_sensor{fx::Pos::from_raw(board::kX0), fx::Pos::from_raw(board::kY0)};
board::RecordingActuator g_actuator{};
board::Tim2Tick g_tick{};
fnode::VehicleNode g_node{board::kNodeConfig, g_can, g_sensor, g_actuator};

}  // namespace

int main() {
  const board::Clocks clk = board::clock_init();
  g_board_status.clock = clk.status;
  board::can_pins_init();
  hal::stm32g4::FdCanConfig can_cfg{};
  can_cfg.kernel_hz = clk.fdcan_hz;  // 170 MHz, or 16 MHz when the clock tree fell back to HSI
  g_board_status.can = g_can.init(can_cfg);
  static_cast<void>(g_node.announce());

  g_board_status.tick_started = g_tick.start(clk.apb1_timer_hz, 1'000'000u / board::kNodeConfig.controller.rate_hz);
  if (!g_board_status.tick_started) return 2;
  for (;;) {
    hal::Tick t{};
    const hal::TickStatus s = g_tick.wait(t);
    if (s != hal::TickStatus::new_period) {
      g_board_status.tick = s;
      return 3;
    }
    g_sensor.set_tick(t.number);
    static_cast<void>(g_node.step(t));
    ++g_board_status.periods;
    g_board_status.missed += t.missed;
  }
}
