// The general leader-follower law, paper Eq. (8), on one axis:
//   u = kp (x_lead - x - d) + kv (v_lead - v) + cp (x_r - x - D) + cv (v_r - v) + a_r
// D is this vehicle's offset in the paper's convention (D = x_r - x in formation, the
// sum of d_j along the chain), d = D - D_lead (x_lead - x in formation). The formation
// lead's "lead" is the reference itself (x_lead = x_r, v_lead = v_r, d = D).
// Cases 1-4 of Sec. III are gain choices (design::case_gains).
//
// Numerics: each position error is formed from absolute fx::Pos values (the offset is
// applied in Pos, exactly) and rounded once to Q15.16; velocity errors are exact Q15.16
// differences (saturating); the four products and a_r are summed exactly in a
// Wide<32> accumulator and rounded once. Hence, against exact arithmetic on the same
// inputs, |u_fixed - u_exact| <= 2^-17 (1 + |kp| + |cp|) unless a term saturates.
// Cost: 4 multiplies, no division. Stateless.
#pragma once

#include "control/formats.hpp"
#include "control/reference.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct LfGains {
  fx::Gain kp{}, kv{}, cp{}, cv{};
};

class LeaderFollowerLaw {
 public:
  constexpr LeaderFollowerLaw() noexcept = default;
  explicit constexpr LeaderFollowerLaw(const LfGains& g) noexcept : g_(g) {}

  /// u for one axis with offsets D (to the reference) and d (to the lead). `self` is
  /// this vehicle's position and rate (measured or estimated), `lead` the lead's
  /// broadcast position and rate. Never fails; saturates.
  [[nodiscard]] constexpr fx::Accel step(const RefAxisSample& ref, fx::Dist D, fx::Dist d, AxisState self,
                                         AxisState lead) const noexcept {
    const fx::Dist e_lead = fx::delta<16>(lead.p.plus(-d), self.p);
    const fx::Dist e_ref = fx::delta<16>(ref.p.plus(-D), self.p);
    const fx::Vel ev_lead = lead.v - self.v;
    const fx::Vel ev_ref = ref.v - self.v;
    fx::Wide<32> acc;
    acc.mac(g_.kp, e_lead).mac(g_.kv, ev_lead).mac(g_.cp, e_ref).mac(g_.cv, ev_ref).add(ref.a);
    return acc.narrow<16>();
  }

  [[nodiscard]] constexpr const LfGains& gains() const noexcept { return g_; }

 private:
  LfGains g_{};
};

}  // namespace fc
