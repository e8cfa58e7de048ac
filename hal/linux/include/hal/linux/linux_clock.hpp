// Linux implementations of hal::Clock and hal::PeriodTick (host only).
//  - LinuxClock: CLOCK_MONOTONIC in microseconds.
//  - LinuxPeriodicTick: the real-time control period from a timerfd on CLOCK_MONOTONIC,
//    absolute expiries t0 + n * period (no drift); period 0 starts at start().
// Cost: now_us() one clock_gettime (vDSO, ~20 ns); poll() one read(); wait() one poll()
// + one read(). No allocation.
#pragma once

#include <cstdint>

#include "hal/clock.hpp"

namespace hal {

class LinuxClock final : public Clock {
 public:
  LinuxClock() noexcept = default;
  [[nodiscard]] std::uint64_t now_us() const noexcept override;
};

class LinuxPeriodicTick final : public PeriodTick {
 public:
  LinuxPeriodicTick() noexcept = default;
  ~LinuxPeriodicTick();  ///< closes the timer
  LinuxPeriodicTick(LinuxPeriodicTick&&) = delete;

  /// Start ticking with the given period (> 0 us); tick 0 is due at once. Restarts the
  /// numbering if already running. Returns false (errno in last_errno()) when the timer
  /// cannot be created or armed, or when period_us == 0.
  [[nodiscard]] bool start(std::uint32_t period_us) noexcept;
  /// As start(), with tick 0 due at CLOCK_MONOTONIC time `t0_us` (already due when it is
  /// past): the phase of the periods is chosen, e.g. a fixed offset after a SYNC frame.
  [[nodiscard]] bool start_at(std::uint64_t t0_us, std::uint32_t period_us) noexcept;
  /// Stop: poll()/wait() return stopped from now on.
  void stop() noexcept;

  /// new_period / not_yet / stopped (never started or stopped) / error (read failed).
  [[nodiscard]] TickStatus poll(Tick& out) noexcept override;
  /// Sleeps in poll(2) on the timer; same results as poll() except not_yet.
  [[nodiscard]] TickStatus wait(Tick& out) noexcept override;
  [[nodiscard]] std::uint32_t period_us() const noexcept override { return period_us_; }

  /// The timerfd (readable when a period started), or -1 when stopped. Owned by this.
  [[nodiscard]] int fd() const noexcept { return fd_; }
  [[nodiscard]] int last_errno() const noexcept { return last_errno_; }

 private:
  int fd_{-1};
  int last_errno_{0};
  std::uint32_t period_us_{0};
  std::uint32_t next_{0};       // number of the next period to report
  std::uint64_t t0_us_{0};      // CLOCK_MONOTONIC start of period 0
};

}  // namespace hal
