// PORT TEMPLATE: copy this folder, rename `myboard`, and fill in every TODO. The four
// classes are what a board implements for fnode::VehicleNode (docs/porting.md gives the
// contract of each: timing, blocking, error values). They compile as they are, and as
// they are every call reports "not ready", so the node runs in its fault/no-bus paths.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/actuator.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/position_sensor.hpp"

namespace myboard {

/// The CAN controller (hal/can_port.hpp). Never blocks; one status per call; frames
/// validated with hal::is_valid before they touch the hardware; counters kept.
class CanPortImpl final : public hal::CanPort {
 public:
  CanPortImpl() noexcept = default;
  /// TODO: clocks, pins, bit timing (500 kbit/s for the shipped scenarios), leave init
  /// mode with a bounded wait. ok, invalid_argument, timeout.
  [[nodiscard]] hal::CanStatus start() noexcept;
  [[nodiscard]] hal::CanStatus send(const hal::CanFrame& frame) noexcept override;
  [[nodiscard]] hal::CanStatus receive(hal::CanFrame& out) noexcept override;
  [[nodiscard]] hal::CanStatus set_filters(std::span<const hal::CanFilter> filters) noexcept override;
  [[nodiscard]] std::size_t filter_capacity() const noexcept override { return 1; }  // TODO: hardware filters
  [[nodiscard]] hal::CanState state() const noexcept override;
  [[nodiscard]] hal::CanCounters counters() const noexcept override { return counters_; }

 private:
  hal::CanCounters counters_{};
  bool started_{false};
};

/// The control-period tick (hal/clock.hpp): a hardware timer interrupt that only counts;
/// poll() turns counts into periods (missed > 0 after an overrun), wait() sleeps (WFI).
class PeriodTickImpl final : public hal::PeriodTick {
 public:
  PeriodTickImpl() noexcept = default;
  /// TODO: program the timer for `period_us` (10 000 for 100 Hz); false if not exact.
  [[nodiscard]] bool start(std::uint32_t period_us) noexcept;
  [[nodiscard]] hal::TickStatus poll(hal::Tick& out) noexcept override;
  [[nodiscard]] hal::TickStatus wait(hal::Tick& out) noexcept override;
  [[nodiscard]] std::uint32_t period_us() const noexcept override { return period_us_; }

 private:
  std::uint32_t period_us_{0};
};

/// The vehicle's own position (hal/position_sensor.hpp): returns the newest buffered
/// sample in O(1); parsing happens where samples arrive (an interrupt, a CAN frame).
class PositionSensorImpl final : public hal::PositionSensor {
 public:
  PositionSensorImpl() noexcept = default;
  [[nodiscard]] hal::SensorStatus read(hal::PositionSample& out) noexcept override;
};

/// The drive (hal/actuator.hpp): applies one command per period, never blocks.
class ActuatorImpl final : public hal::Actuator {
 public:
  ActuatorImpl() noexcept = default;
  [[nodiscard]] hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override;
};

}  // namespace myboard
