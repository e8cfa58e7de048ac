// Rate-free law, paper Eqs. (24)-(28), one axis:
//   eps = x_r - x - D,   beta' = -tau1 beta + k1 eps,
//   u = (gamma + k1^2) eps - k1 tau1 beta + a_r.
// The beta filter is discretised exactly for eps held over the period (ZOH):
//   beta_{k+1} = fb beta_k + gb eps_k,   fb = exp(-tau1 dt), gb = k1 (1 - fb) / tau1
// u_k uses beta_k, then beta is advanced with eps_k (no algebraic loop).
// Rates for the flatness transform come from a separate rate source (the paper uses
// the passive filter, tau2, k2: Eq. 29).
// Numerics: eps formed from Pos (offset applied exactly) and rounded once to Q15.16;
// beta in Hi32 (Q31.32); u summed in 64 bits and rounded once:
// |u_fixed - u_exact| <= 2^-17 (1 + g_eps) + 2^-33 g_beta. Cost: 4 multiplies.
#pragma once

#include "control/formats.hpp"
#include "control/reference.hpp"
#include "control/wide_int.hpp"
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
  // State only (8 bytes); coefficients and the offset D are passed to step().

  /// beta(0) (the paper starts from 0).
  constexpr void reset(fx::Q<16> beta0) noexcept { beta_ = Hi32::from(beta0); }
  [[nodiscard]] constexpr Hi32 beta() const noexcept { return beta_; }

  /// u for this period from the own position x and offset D; advances beta.
  /// Never fails; saturates.
  constexpr fx::Accel step(const RateFreeCoef& c, fx::Dist D, const RefAxisSample& ref, fx::Pos x) noexcept {
    const fx::Dist eps = fx::delta<16>(ref.p.plus(-D), x);
    std::int64_t acc = static_cast<std::int64_t>(c.g_eps.raw) * eps.raw;              // Q32
    acc = fx::sub_sat64(acc, detail::mul_shift32(beta_.raw, c.g_beta.raw, 16));          // Q32
    acc = fx::add_sat64(acc, fx::shift_round64(ref.a.raw, -16));
    beta_.raw = fx::add_sat64(detail::mul_shift32(beta_.raw, c.fb.raw, 30),
                              fx::shift_round64(static_cast<std::int64_t>(c.gb.raw) * eps.raw, 8));
    return Hi32{acc}.as<16>();
  }


 private:
  Hi32 beta_{};
};

}  // namespace fc
