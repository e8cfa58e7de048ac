// Luenberger observer, paper Eqs. (15)-(19), one axis, discretised in predictor form,
// in deviation coordinates.
//
// Continuous (paper Eq. 16): x_hat' = (A1 + A2) x_hat + B1 x_lead + B2 x_r + B3
// + L (x_m - C x_hat). Its model input differs from the applied control u (which uses
// the measured position) by (kp + cp)(x - x_hat), so it equals a known-input observer
// with gain [L1, L2 + kp + cp]; the error poles are the roots of
// s^2 + L1 s + (kp + cp + L2) (Eq. 18; checked in tests/unit/control).
//
// Discrete: ZOH double integrator with the known applied input u,
//   x_hat+ = x_hat + h v_hat + g u + l1 (y - x_hat)
//   v_hat+ = v_hat + h u + l2 (y - x_hat)          h = dt, g = dt^2 / 2
// whose error matrix [[1 - l1, dt], [-l2, 1]] has char. polynomial
// z^2 - (2 - l1) z + (1 - l1 + l2 dt). design::luenberger_coef picks
//   l1 = 2 - (z1 + z2),  l2 = (z1 z2 - 1 + l1) / dt,  z_j = exp(lambda_j dt).
// What runs here is the same observer on the deviation from the slot, d = x - S with
// S(n+1) = S(n) + h v_r + g a_r and v_r(n+1) = v_r(n) + h a_r (exact for the
// constant-acceleration reference): d_hat = x_hat - S, dv_hat = v_hat - v_r obey the
// same recursion with the input u - a_r, so the estimates are the same numbers, without
// any absolute quantity.
//
// Use per period: rate() (the prediction for this period, used in the law), then
// update(d, u - a_r) with this period's measured deviation and applied input.
// Numerics: d_hat and dv_hat in 64 bits with 32 fraction bits (increments h u ~ 1e-2
// LSB of Q15.16 are kept); the innovation d - d_hat narrowed to Q11.20 (saturating at
// +-2048 units); every product 32x32 -> 64 bits. Cost: 5 multiplies.
#pragma once

#include <cstdint>

#include "control/formats.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct LuenbergerCoef {
  fx::Coef l1{};     ///< dimensionless, (0, 2) for a stable design
  RateGain l2{};     ///< 1/s
  fx::Coef h{};      ///< dt in s (dt < 2 s)
  fx::Coef g{};      ///< dt^2 / 2 in s^2
};

class LuenbergerObserver {
 public:
  // State only (16 bytes); the coefficients are passed to update() so that the two
  // axes of a VehicleController share one copy.

  /// Initial estimates: deviation d0 and deviation rate dv0 (the paper perturbs the
  /// initial rate estimate).
  constexpr void reset(fx::Dist d0, fx::Vel dv0) noexcept {
    d_ = static_cast<std::int64_t>(d0.raw) * 65536;
    v_ = static_cast<std::int64_t>(dv0.raw) * 65536;
  }
  /// Current estimates (valid for this period, before update()): deviation and its rate.
  [[nodiscard]] constexpr fx::Dist deviation() const noexcept { return fx::Dist::from_raw(detail::narrow_any(d_, 16)); }
  [[nodiscard]] constexpr FX_INLINE fx::Vel rate() const noexcept { return fx::Vel::from_raw(detail::narrow_any(v_, 16)); }
  /// The states with 32 fraction bits (tests).
  [[nodiscard]] constexpr std::int64_t deviation_q32() const noexcept { return d_; }
  [[nodiscard]] constexpr std::int64_t rate_q32() const noexcept { return v_; }

  /// Advance one period with the measured deviation d and the applied input relative to
  /// the reference, u - a_r. Never fails; saturates the innovation.
  constexpr FX_INLINE void update(const LuenbergerCoef& c, fx::Dist d, fx::Accel u_dev) noexcept {
    update(c, d, u_dev, rate());
  }
  /// update() with this period's rate() already formed (the controller has it: one
  /// narrowing of the state fewer per period). `rate_now` must be rate().
  constexpr FX_INLINE void update(const LuenbergerCoef& c, fx::Dist d, fx::Accel u_dev, fx::Vel rate_now) noexcept {
    using detail::mul32x32;
    using detail::rshift_round;
    // Each increment is below 2^62 in magnitude (32x32 products, shifted); the states
    // saturate, so any input sequence stays defined.
    const std::int64_t e = fx::sub_sat64(static_cast<std::int64_t>(d.raw) * 65536, d_);  // Q32
    const std::int32_t innov = detail::narrow_any(e, 12);                                 // Q20
    const std::int32_t v16 = rate_now.raw;                                            // Q16: narrow_any(v_, 16)
    d_ = fx::add_sat64(d_, rshift_round(mul32x32(c.h.raw, v16) + mul32x32(c.g.raw, u_dev.raw), 14)    // Q46 -> Q32
                               + rshift_round(mul32x32(c.l1.raw, innov), 18));                        // Q50 -> Q32
    v_ = fx::add_sat64(v_, rshift_round(mul32x32(c.h.raw, u_dev.raw), 14)                            // Q46 -> Q32
                               + rshift_round(mul32x32(c.l2.raw, innov), 8));                         // Q40 -> Q32
  }

 private:
  std::int64_t d_{0};
  std::int64_t v_{0};
};

}  // namespace fc
