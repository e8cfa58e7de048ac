// Passive (first-order) filter rate estimate, paper Eqs. (20)-(22), one axis, in
// deviation coordinates.
//
// Paper: phi' = -tau phi + k x, x_hat' = tau x - (tau^2 / k) phi + a_r / tau.
// phi grows without bound with x, so the state is z = (tau / k) phi, a unity-gain
// low-pass of position: z' = tau (x - z), and the estimate is
// x_hat' = tau (x - z) + a_r / tau. k only scales initial-condition errors
// (phi(0) = (k / tau) z(0); design::z_from_phi / phi_from_z do the mapping).
//
// Discrete (exact for x held over each period, current sample included):
//   z_k = z_{k-1} + alpha (x_k - z_{k-1}),   alpha = 1 - exp(-tau dt)
//   v_hat_k = c1 (x_k - z_k) + c2 a_r
// with q = 1 - alpha, c1 = (1 - q) / (q dt), c2 = dt / 2 + q dt / (1 - q): at steady
// state v_hat is exact for constant-velocity and constant-acceleration trajectories
// (docs/control.md). What is kept here is zeta = z - S, the filter state relative to
// the slot S: with d = x - S, x - z = d - zeta, and the update becomes
//   zeta <- zeta - (S_k - S_{k-1})  (the slot moved),  zeta += alpha (d_k - zeta)
// which is the same filter with no absolute quantity (the slot's step is a 64-bit
// difference the controller forms once per period).
// Numerics: zeta in 64 bits with 32 fraction bits; e = d - zeta (after the slot's step)
// narrowed once to Q11.20 (saturating at +-2048 units: the filter's lag v / c1 stays far
// below it for every speed the formats carry and tau >= 16 / s); p = alpha e, one 32x32
// -> 64-bit product, gives both the state's increment (p rounded to Q32) and the second
// innovation d - zeta_k = (1 - alpha) e = e - p (p rounded to Q20: no second 64-bit
// difference and narrowing; |p| <= |e|, so no overflow); the estimate c1 (e - p) + c2 a_r
// rounded once to Q15.16. Against exact arithmetic the second innovation is within
// dz + 2^-20 (dz: the state's own error bound, 2^-21 + 2^-33 / alpha; 2^-21 from e and
// 2^-21 from p's rounding), the estimate within c1 (dz + 2^-20) + 2^-17 (tests/unit/
// control "PassiveFilterMatchesOracle"). Cost: 3 multiplies per period.
#pragma once

#include <cstdint>

#include "control/formats.hpp"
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

  /// The state before the first sample: zeta = z - S, given as a deviation.
  constexpr void reset(fx::Dist zeta0) noexcept { z_ = static_cast<std::int64_t>(zeta0.raw) * 65536; }
  /// zeta = z - S with 32 fraction bits.
  [[nodiscard]] constexpr std::int64_t state_q32() const noexcept { return z_; }

  /// Filter this period's deviation sample d after the slot moved by `slot_step` (Q32
  /// units, S_k - S_{k-1}) and return the (absolute) rate estimate. Never fails;
  /// saturates.
  constexpr FX_INLINE fx::Vel step(const PassiveCoef& c, fx::Dist d, std::int64_t slot_step, fx::Accel a_r) noexcept {
    using detail::mul32x32;
    using detail::rshift_round;
    // The state's updates saturate (any input, e.g. a slot that jumps by 2^63, stays
    // defined); in range they are plain additions.
    const std::int64_t d32 = static_cast<std::int64_t>(d.raw) * 65536;
    z_ = fx::sub_sat64(z_, slot_step);
    const std::int32_t e = detail::narrow_any(fx::sub_sat64(d32, z_), 12);             // Q20
    const std::int64_t p = mul32x32(c.alpha.raw, e);                                   // Q50, |p| <= |e| 2^30
    z_ = fx::add_sat64(z_, rshift_round(p, 18));                                       // Q50 -> Q32
    const std::int32_t r = e - static_cast<std::int32_t>(rshift_round(p, 30));          // (1 - alpha) e, Q20
    const std::int64_t v = mul32x32(c.c1.raw, r) + mul32x32(c.c2.raw, a_r.raw);    // Q40 + Q40
    return fx::Vel::from_raw(detail::narrow(v, 24));
  }

 private:
  std::int64_t z_{0};
};

}  // namespace fc
