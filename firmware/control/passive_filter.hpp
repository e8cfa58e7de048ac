// Passive (first-order) filter rate estimate, paper Eqs. (20)-(22), one axis.
//
// Paper: phi' = -tau phi + k x, x_hat' = tau x - (tau^2 / k) phi + a_r / tau.
// phi grows without bound with x, so the state kept here is z = (tau / k) phi, a
// unity-gain low-pass of position (fx::Pos): z' = tau (x - z), and the estimate is
// x_hat' = tau (x - z) + a_r / tau. k only scales initial-condition errors
// (phi(0) = (k / tau) z(0); design::z_from_phi / phi_from_z do the mapping).
//
// Discrete (exact for x held over each period, current sample included):
//   z_k = z_{k-1} + alpha (x_k - z_{k-1}),   alpha = 1 - exp(-tau dt)
//   v_hat_k = c1 (x_k - z_k) + c2 a_r
// with q = 1 - alpha, c1 = (1 - q) / (q dt), c2 = dt / 2 + q dt / (1 - q): at steady
// state v_hat is exact for constant-velocity and constant-acceleration trajectories
// (derivation in docs/control.md; c1 -> tau, c2 -> 1/tau as dt -> 0). The host computes
// c1, c2 from the *quantised* alpha, so exactness is limited only by the Q20/Q24
// rounding of c1, c2 (see docs/control.md for the error bound).
// Cost: 3 multiplies per period.
#pragma once

#include "control/formats.hpp"
#include "control/wide_int.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct PassiveCoef {
  fx::Coef alpha{};   ///< 1 - exp(-tau dt), in (0, 1]
  RateGain c1{};      ///< 1/s
  TimeCoef c2{};      ///< s
};

class PassiveFilter {
 public:
  // State only (8 bytes); coefficients are passed to step().

  constexpr void reset(fx::Pos z0) noexcept { z_ = z0; }
  [[nodiscard]] constexpr fx::Pos state() const noexcept { return z_; }

  /// Filter this period's position sample x and return the rate estimate.
  /// Never fails; saturates.
  constexpr fx::Vel step(const PassiveCoef& c, fx::Pos x, fx::Accel a_r) noexcept {
    const std::int64_t diff = fx::sub_sat64(x.raw, z_.raw);
    z_ = fx::Pos::from_raw(fx::add_sat64(z_.raw, detail::mul_shift32(diff, c.alpha.raw, 30)));
    const std::int64_t r = fx::sub_sat64(x.raw, z_.raw);
    const std::int64_t v = fx::add_sat64(detail::mul_shift32(r, c.c1.raw, 20),
                                         fx::shift_round64(static_cast<std::int64_t>(c.c2.raw) * a_r.raw, 8));
    return Hi32{v}.as<16>();
  }


 private:
  fx::Pos z_{};
};

}  // namespace fc
