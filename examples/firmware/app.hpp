// The example firmware's pieces that are not the formation core: a control-period tick
// on SysTick (every Cortex-M has it), a stand-in position sensor and actuator. A real
// vehicle replaces ParkedSensor and RecordingActuator with its drivers; the node does
// not change (docs/porting.md says what each must do).
#pragma once

#include <cstdint>

#include "hal/actuator.hpp"
#include "hal/clock.hpp"
#include "hal/position_sensor.hpp"

namespace app {

/// hal::PeriodTick on the SysTick interrupt. The interrupt only counts; poll() turns the
/// count into period numbers (period 0 starts at start()); wait() sleeps in WFI with
/// interrupts masked around the check, so a tick between the check and the WFI is not
/// lost.
class SysTickTick final : public hal::PeriodTick {
 public:
  SysTickTick() noexcept = default;
  /// SysTick from the core clock, one interrupt per `period_us`. False (nothing started)
  /// when the reload does not fit SysTick's 24 bits or the period is not a whole number
  /// of core clocks.
  [[nodiscard]] bool start(std::uint32_t core_hz, std::uint32_t period_us) noexcept;
  [[nodiscard]] hal::TickStatus poll(hal::Tick& out) noexcept override;
  [[nodiscard]] hal::TickStatus wait(hal::Tick& out) noexcept override;
  [[nodiscard]] std::uint32_t period_us() const noexcept override { return period_us_; }

 private:
  std::uint32_t period_us_{0};
  std::uint32_t reported_{0};
  bool first_{true};
  bool started_{false};
};

/// Stand-in sensor: a vehicle parked at (x0, y0), reported fresh every period.
class ParkedSensor final : public hal::PositionSensor {
 public:
  ParkedSensor(fx::Pos x0, fx::Pos y0) noexcept : x_(x0), y_(y0) {}
  void set_tick(std::uint32_t tick) noexcept { tick_ = tick; }
  [[nodiscard]] hal::SensorStatus read(hal::PositionSample& out) noexcept override;

 private:
  fx::Pos x_, y_;
  std::uint32_t tick_{0};
};

/// Stand-in actuator: keeps the last command (read it with a debugger).
class RecordingActuator final : public hal::Actuator {
 public:
  RecordingActuator() noexcept = default;
  [[nodiscard]] hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override;
  [[nodiscard]] const hal::ActuatorCommand& last() const noexcept { return last_; }
  [[nodiscard]] std::uint32_t commands() const noexcept { return commands_; }

 private:
  hal::ActuatorCommand last_{};
  std::uint32_t commands_{0};
};

}  // namespace app

extern "C" void SysTick_Handler();
