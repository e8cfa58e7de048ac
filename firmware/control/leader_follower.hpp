// The general leader-follower law, paper Eq. (8), on one axis, in deviation form:
//   u = kp (x_lead - x - d) + kv (v_lead - v) + cp (x_r - x - D) + cv (v_r - v) + a_r
// With the deviations from the slots, dx = x - (x_r - D) and dx_L = x_lead - (x_r -
// D_lead), and d = D - D_lead, the position errors are x_lead - x - d = dx_L - dx and
// x_r - x - D = -dx (the velocity errors likewise), so
//   u = a_r + kp dx_L + kv dv_L + nk dx + nc dv,   nk = -(kp + cp),  nc = -(kv + cv).
// The formation lead's "lead" is the reference itself (dx_L = dv_L = 0, d = D); a lost
// lead tracked at its ideal slot is the same (the node decides, docs/node.md).
// Cases 1-4 of Sec. III are gain choices (design::case_gains).
//
// Numerics: four 32x32 -> 64-bit products (SMLAL) and a_r summed exactly in 64 bits
// and rounded once to Q15.16 (saturating only there). No overflow is possible: the
// gains are bounded by |g| <= 2^12 (LfCoef::valid, checked at configuration), so each
// product is below 2^59 in magnitude and the sum below 2^62. Against exact arithmetic
// on the same inputs, |u_fixed - u_exact| <= 2^-17 (half an LSB) unless u saturates.
// Cost: 4 multiply-accumulates. Stateless.
#pragma once

#include "control/formats.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct LfGains {
  fx::Gain kp{}, kv{}, cp{}, cv{};
};

/// Eq. (8)'s gains in deviation form (see the header comment).
struct LfCoef {
  fx::Gain kp{}, kv{}, nk{}, nc{};
  static constexpr std::int32_t max_raw = std::int32_t{1} << (12 + 16);  ///< |g| <= 2^12

  [[nodiscard]] static constexpr LfCoef from(const LfGains& g) noexcept {
    return LfCoef{g.kp, g.kv, -(g.kp + g.cp), -(g.kv + g.cv)};
  }
  [[nodiscard]] static constexpr bool in_range(fx::Gain g) noexcept { return g.raw <= max_raw && g.raw >= -max_raw; }
  /// Every gain and both sums within +-2^12 (the no-overflow bound above).
  [[nodiscard]] static constexpr bool valid(const LfGains& g) noexcept {
    const LfCoef c = from(g);
    return in_range(g.kp) && in_range(g.kv) && in_range(g.cp) && in_range(g.cv) && in_range(c.nk) && in_range(c.nc);
  }
};

class LeaderFollowerLaw {
 public:
  constexpr LeaderFollowerLaw() noexcept = default;
  explicit constexpr LeaderFollowerLaw(const LfGains& g) noexcept : c_(LfCoef::from(g)) {}

  /// u for one axis from this vehicle's deviation `self` (position and the rate the
  /// law uses), the lead's deviation `lead` at the same tick, and the reference
  /// acceleration a_r. Never fails; saturates only the result.
  [[nodiscard]] constexpr FX_INLINE fx::Accel step(fx::Accel a_r, AxisDev self, AxisDev lead) const noexcept {
    using detail::mul32x32;
    std::int64_t acc = static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::int64_t>(a_r.raw)) << 16);
    acc += mul32x32(c_.kp.raw, lead.p.raw);
    acc += mul32x32(c_.kv.raw, lead.v.raw);
    acc += mul32x32(c_.nk.raw, self.p.raw);
    acc += mul32x32(c_.nc.raw, self.v.raw);
    return fx::Accel::from_raw(detail::narrow(acc, 16));
  }

  [[nodiscard]] constexpr const LfCoef& coef() const noexcept { return c_; }

 private:
  LfCoef c_{};
};

}  // namespace fc
