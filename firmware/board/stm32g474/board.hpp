// NUCLEO-G474RE-class board support of the CAN FD formation image (docs/board.md): clock
// tree, FDCAN1 pins, the TIM2 control-period tick, and stand-ins for the vehicle's
// sensor and actuator. Errors are values; nothing allocates; no floating point.
#pragma once

#include <cstdint>

#include "fixed/fixed.hpp"
#include "hal/actuator.hpp"
#include "hal/clock.hpp"
#include "hal/position_sensor.hpp"

namespace board {

enum class ClockStatus : std::uint8_t {
  ok = 0,          ///< HSE 24 MHz -> PLL -> 170 MHz (boost mode), APB1 = APB2 = 170 MHz
  hse_timeout,     ///< HSERDY never set: HSI 16 MHz, all buses 16 MHz
  pll_timeout,     ///< PLLRDY never set: HSI 16 MHz
  switch_timeout,  ///< SWS did not report the PLL: HSI 16 MHz
};

struct Clocks {
  ClockStatus status{ClockStatus::hse_timeout};
  std::uint32_t sysclk_hz{16'000'000};
  std::uint32_t fdcan_hz{16'000'000};     ///< FDCAN kernel clock = PCLK1 (CCIPR.FDCANSEL = 10)
  std::uint32_t apb1_timer_hz{16'000'000};  ///< TIM2 (PCLK1, APB1 undivided)
};

/// HSE (24 MHz crystal on the NUCLEO's ST-LINK MCO or X3) -> PLL (M 6, N 85, R 2) ->
/// SYSCLK 170 MHz in range 1 boost mode, flash 4 wait states, AHB/APB1/APB2 /1, FDCAN
/// kernel clock = PCLK1. Bounded waits; on a timeout the chip stays on HSI 16 MHz and the
/// result carries the frequencies in force (the FDCAN timing is then computed for 16 MHz).
[[nodiscard]] Clocks clock_init(std::uint32_t polls = 200'000) noexcept;

/// RCC enable of GPIOA and FDCAN, kernel clock PCLK1, PA11 = FDCAN1_RX, PA12 = FDCAN1_TX
/// in AF9 (pull-up on RX).
void can_pins_init() noexcept;

/// hal::PeriodTick on TIM2's update interrupt (IRQ 28), as on the STM32F405 image.
class Tim2Tick final : public hal::PeriodTick {
 public:
  Tim2Tick() noexcept = default;
  /// false (nothing started) when the period cannot be made exactly.
  [[nodiscard]] bool start(std::uint32_t timer_hz, std::uint32_t period_us) noexcept;
  [[nodiscard]] hal::TickStatus poll(hal::Tick& out) noexcept override;
  [[nodiscard]] hal::TickStatus wait(hal::Tick& out) noexcept override;
  [[nodiscard]] std::uint32_t period_us() const noexcept override { return period_us_; }

 private:
  std::uint32_t period_us_{0};
  std::uint32_t reported_{0};
  bool first_{true};
  bool started_{false};
};

/// Stand-in sensor (the board has no odometry): the vehicle parked at its start, a fresh
/// sample every period. A vehicle replaces it with its driver (docs/porting.md).
class ParkedSensor final : public hal::PositionSensor {
 public:
  ParkedSensor(fx::Pos x0, fx::Pos y0) noexcept : x_(x0), y_(y0) {}
  void set_tick(std::uint32_t tick) noexcept { tick_ = tick; }
  [[nodiscard]] hal::SensorStatus read(hal::PositionSample& out) noexcept override;

 private:
  fx::Pos x_, y_;
  std::uint32_t tick_{0};
};

/// Stand-in actuator (no drive): keeps the last command for a debugger.
class RecordingActuator final : public hal::Actuator {
 public:
  RecordingActuator() noexcept = default;
  [[nodiscard]] hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override;
  [[nodiscard]] std::uint32_t commands() const noexcept { return commands_; }

 private:
  hal::ActuatorCommand last_{};
  std::uint32_t commands_{0};
};

}  // namespace board

extern "C" void TIM2_IRQHandler();
