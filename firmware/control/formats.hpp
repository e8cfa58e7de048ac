// Q formats used by the control laws in addition to those of fixed/fixed.hpp.
// See docs/control.md, "Numeric formats of the laws".
#pragma once

#include <cstdint>

#include "fixed/fixed.hpp"

namespace fc {

/// Rate-type coefficient (1/s), e.g. an observer gain l2 or the passive-filter rate
/// coefficient c1: Q11.20, range +-2048 /s, resolution 9.5e-7 /s.
using RateGain = fx::Q<20>;
/// Time-type coefficient (s), e.g. the passive-filter acceleration coefficient c2 or
/// the rate-free filter input gain: Q7.24, range +-128, resolution 6e-8.
using TimeCoef = fx::Q<24>;

/// A high-resolution internal state (rate estimate, filter state): int64 with 32
/// fraction bits, the resolution of fx::Pos, so per-period increments of order
/// dt * LSB are not lost. Never leaves a law class; outputs are narrowed to Q15.16.
struct Hi32 {
  std::int64_t raw{0};
  template <int F>
  [[nodiscard]] static constexpr Hi32 from(fx::Q<F> q) noexcept {
    return Hi32{fx::shift_round64(q.raw, F - 32)};
  }
  template <int F>
  [[nodiscard]] constexpr fx::Q<F> as() const noexcept {
    return fx::Q<F>::from_raw(fx::sat32(fx::shift_round64(raw, 32 - F)));
  }
};

/// One axis of a vehicle's state as it is used by the laws: absolute position and
/// rate (measured or estimated).
struct AxisState {
  fx::Pos p{};
  fx::Vel v{};
};

}  // namespace fc
