// Luenberger observer, paper Eqs. (15)-(19), one axis, discretised in predictor form.
//
// Continuous (paper Eq. 16): x_hat' = (A1 + A2) x_hat + B1 x_lead + B2 x_r + B3
// + L (x_m - C x_hat). Its model input differs from the applied control u (which uses
// the measured position) by (kp + cp)(x - x_hat), so it equals a known-input observer
// with gain [L1, L2 + kp + cp]; the error poles are the roots of
// s^2 + L1 s + (kp + cp + L2) (Eq. 18; checked in tests/unit/control).
//
// Discrete (what runs here): ZOH double integrator with the known applied input u,
//   x_hat+ = x_hat + h v_hat + g u + l1 (y - x_hat)
//   v_hat+ = v_hat + h u + l2 (y - x_hat)          h = dt, g = dt^2 / 2
// whose error matrix [[1 - l1, dt], [-l2, 1]] has char. polynomial
// z^2 - (2 - l1) z + (1 - l1 + l2 dt). design::luenberger_coef picks
//   l1 = 2 - (z1 + z2),  l2 = (z1 z2 - 1 + l1) / dt,  z_j = exp(lambda_j dt)
// so the discrete error poles equal exp(lambda dt) of the continuous ones exactly (up
// to the Q30/Q20 quantisation of l1, l2; see docs/control.md).
//
// Use per period: rate() (the prediction for this period, used in the law), then
// update(y, u) with this period's measurement and applied input.
// Numerics: x_hat in fx::Pos, v_hat in Hi32 (Q31.32): increments h*u ~ 1e-2 LSB of
// Q15.16 are kept. Innovation y - x_hat is exact in 64 bits. Cost: 5 multiplies.
#pragma once

#include "control/formats.hpp"
#include "control/wide_int.hpp"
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

  /// Initial estimates (the paper perturbs the initial rate estimate).
  constexpr void reset(fx::Pos p0, fx::Vel v0) noexcept {
    p_ = p0;
    v_ = Hi32::from(v0);
  }
  /// Current position and rate estimate (valid for this period, before update()).
  [[nodiscard]] constexpr fx::Pos position() const noexcept { return p_; }
  [[nodiscard]] constexpr fx::Vel rate() const noexcept { return v_.as<16>(); }
  [[nodiscard]] constexpr Hi32 rate_hi() const noexcept { return v_; }

  /// Advance one period with measurement y and applied input u (linear-model
  /// acceleration). Never fails; saturates.
  constexpr void update(const LuenbergerCoef& c, fx::Pos y, fx::Accel u) noexcept {
    const std::int64_t innov = fx::sub_sat64(y.raw, p_.raw);  // Q32
    const std::int64_t gu = fx::shift_round64(static_cast<std::int64_t>(c.g.raw) * u.raw, 14);   // Q30*Q16 -> Q32
    const std::int64_t hu = fx::shift_round64(static_cast<std::int64_t>(c.h.raw) * u.raw, 14);
    const std::int64_t hv = detail::mul_shift32(v_.raw, c.h.raw, 30);
    const std::int64_t l1i = detail::mul_shift32(innov, c.l1.raw, 30);
    const std::int64_t l2i = detail::mul_shift32(innov, c.l2.raw, 20);
    p_ = fx::Pos::from_raw(fx::add_sat64(p_.raw, fx::add_sat64(fx::add_sat64(hv, gu), l1i)));
    v_.raw = fx::add_sat64(v_.raw, fx::add_sat64(hu, l2i));
  }


 private:
  fx::Pos p_{};
  Hi32 v_{};
};

}  // namespace fc
