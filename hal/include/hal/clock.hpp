// Time for the node: a monotonic microsecond clock and the control-period tick.
//
// The node runs one control period per tick. Where ticks come from is the
// implementation's business:
//  - on an MCU, a hardware timer interrupt sets a flag / counter;
//  - on Linux in real-time mode, a timerfd or clock_nanosleep (hal::LinuxPeriodicTick);
//  - in the simulator's lockstep mode, SYNC frames on a CanPort: an implementation of
//    PeriodTick that reads the simulator's SYNC frames and reports their tick number.
// All of them fit the same shape: poll() asks "has a new period started?" without
// blocking; wait() blocks until one has (the MCU version may sleep in WFI).
//
// Same conventions as CanPort: abstract class with a protected non-virtual destructor
// (no deletion through the interface, no operator delete in target images), so every
// implementation must be `final`; noexcept; no heap; not re-entrant.
#pragma once

#include <cstdint>

namespace hal {

/// Monotonic time since an unspecified origin (boot, process start, simulation start).
class Clock {
 public:
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;

  /// Microseconds since the clock's origin; never decreases. 2^64 us = 584 000 years.
  /// Cost: a register read (MCU) or one clock_gettime (Linux, vDSO).
  [[nodiscard]] virtual std::uint64_t now_us() const noexcept = 0;

 protected:
  Clock() noexcept = default;
  ~Clock() = default;
};

/// What a tick source reports.
enum class TickStatus : std::uint8_t {
  new_period = 0,  ///< a period started: `Tick` is written
  not_yet,         ///< poll(): no new period since the last report (`Tick` untouched)
  stopped,         ///< the source ended (simulator finished, timer closed): stop the loop
  error,           ///< the source failed (OS error, malformed SYNC): `Tick` untouched
};

[[nodiscard]] constexpr const char* to_string(TickStatus s) noexcept {
  switch (s) {
    case TickStatus::new_period: return "new_period";
    case TickStatus::not_yet: return "not_yet";
    case TickStatus::stopped: return "stopped";
    case TickStatus::error: return "error";
  }
  return "?";
}

/// One control period as reported by a tick source.
struct Tick {
  std::uint32_t number{0};    ///< period index: 0 for the first period, +1 per period
                              ///< (wraps after 2^32 periods: 497 days at 100 Hz)
  std::uint64_t start_us{0};  ///< when the period started, in the source's time base
                              ///< (the Clock's for real time, simulated time in lockstep)
  std::uint32_t missed{0};    ///< periods skipped since the previous report (the caller
                              ///< overran, or SYNC frames were lost); `number` already
                              ///< includes them
};

/// The control-period tick. The node calls poll() (or wait()) once per loop turn and
/// runs one period for each new_period.
class PeriodTick {
 public:
  PeriodTick(const PeriodTick&) = delete;
  PeriodTick& operator=(const PeriodTick&) = delete;

  /// Non-blocking: new_period (with `out` filled) when at least one period started since
  /// the last report, otherwise not_yet; stopped / error as above. When several periods
  /// have elapsed, one new_period is reported with the newest number and `missed` > 0.
  /// Cost: O(1); Linux: one read() on a timerfd.
  [[nodiscard]] virtual TickStatus poll(Tick& out) noexcept = 0;

  /// Blocking: returns when poll() would return something other than not_yet, with
  /// the same meaning. An implementation that cannot block (bare-metal without an idle
  /// hook) may spin on poll().
  [[nodiscard]] virtual TickStatus wait(Tick& out) noexcept = 0;

  /// Nominal period length in microseconds (> 0).
  [[nodiscard]] virtual std::uint32_t period_us() const noexcept = 0;

 protected:
  PeriodTick() noexcept = default;
  ~PeriodTick() = default;
};

}  // namespace hal
