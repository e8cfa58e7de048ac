// Rate-free law, paper Eqs. (24)-(28), one axis, in deviation form:
//   eps = x_r - x - D = -dx,   beta' = -tau1 beta + k1 eps,
//   u = (gamma + k1^2) eps - k1 tau1 beta + a_r.
// The beta filter is discretised exactly for eps held over the period (ZOH):
//   beta_{k+1} = fb beta_k + gb eps_k,   fb = exp(-tau1 dt), gb = k1 (1 - fb) / tau1
// u_k uses beta_k, then beta is advanced with eps_k (no algebraic loop).
// Rates for the flatness transform come from a separate rate source (the paper uses
// the passive filter, tau2, k2: Eq. 29).
// Numerics: beta in 64 bits with 32 fraction bits, narrowed to Q11.20 for its products
// (fb beta is formed as beta - (1 - fb) beta, so only the small term is narrowed);
// with eps = -dx the coefficients are applied as (gamma + k1^2)(-dx) etc. through
// 32x32 -> 64-bit products; u summed in 64 bits and rounded once:
// |u_fixed - u_exact| <= 2^-17 + 2^-21 g_beta. Cost: 4 multiplies.
#pragma once

#include <cstdint>

#include "control/formats.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct RateFreeCoef {
  fx::Coef fb{};      ///< exp(-tau1 dt), in (0, 1)
  TimeCoef gb{};      ///< k1 (1 - fb) / tau1
  fx::Gain g_eps{};   ///< gamma + k1^2
  fx::Gain g_beta{};  ///< k1 tau1
};

class RateFreeLaw {
 public:
  // State only (8 bytes); coefficients are passed to step().

  /// beta(0) (the paper starts from 0).
  constexpr void reset(fx::Q<16> beta0) noexcept { beta_ = static_cast<std::int64_t>(beta0.raw) * 65536; }
  /// beta with 32 fraction bits.
  [[nodiscard]] constexpr std::int64_t beta_q32() const noexcept { return beta_; }

  /// u for this period from the own deviation dx and a_r; advances beta.
  /// Never fails; saturates.
  constexpr FX_INLINE fx::Accel step(const RateFreeCoef& c, fx::Dist dx, fx::Accel a_r) noexcept {
    using detail::mul32x32;
    using detail::rshift_round;
    const std::int32_t b20 = detail::narrow_any(beta_, 12);                                  // Q20
    const std::int32_t eps = dx.raw == INT32_MIN ? INT32_MAX : -dx.raw;                  // Q16
    std::int64_t acc = static_cast<std::int64_t>(a_r.raw) * 65536;                       // Q32
    acc += mul32x32(c.g_eps.raw, eps);                                                   // Q32
    acc -= rshift_round(mul32x32(c.g_beta.raw, b20), 4);                                 // Q36 -> Q32
    // fb beta = beta - (1 - fb) beta: only the small term is formed from the narrowed beta.
    const std::int32_t q = fx::Coef::one().raw - c.fb.raw;                               // 1 - fb, Q30
    beta_ = fx::add_sat64(beta_, rshift_round(mul32x32(c.gb.raw, eps), 8) - rshift_round(mul32x32(q, b20), 18));  // Q40, Q50 -> Q32
    return fx::Accel::from_raw(detail::narrow(acc, 16));
  }

 private:
  std::int64_t beta_{0};
};

}  // namespace fc
