// Slot trajectory: see slot.hpp and docs/control.md, "Slot trajectory".
#include "control/slot.hpp"

namespace fc {

namespace {

/// The constants of one axis: S(0) = x0 - D, V, H (96 fraction bits).
struct AxisConst {
  Fix128 p0, v, h;
};
AxisConst axis_const(const RefAxisConfig& c, fx::Dist D) noexcept {
  // x0 (Q32) and D (Q16) to 96 fraction bits; V with v_frac, H = A / 2 with a_frac + 1.
  return AxisConst{add128(fix128_from(c.x0.raw, 64), neg128(fix128_from(D.raw, 80))), fix128_from(c.v_tick, 96 - c.v_frac),
                   fix128_from(c.a_tick, 95 - c.a_frac)};
}

}  // namespace

ReferenceError SlotTrajectory::configure(const ReferenceConfig& ref, const std::array<fx::Dist, 2>& D) noexcept {
  const ReferenceError e = ref.validate();
  if (e != ReferenceError::Ok) return e;
  ref_ = &ref;
  D_ = D;
  const std::uint64_t R = ref.rate_hz;
  for (std::size_t i = 0; i < 2; ++i) {
    const AxisConst k = axis_const(ref.axis[i], D[i]);
    Axis& a = ax_[i];
    a.h2 = add128(k.h, k.h);
    a.h2r = round_fix96(mul128(k.h, 2u * R));
    a.a = fx::Accel::from_raw(round_q16(mul128(k.h, 2u * R * R)));
  }
  have_ = false;
  return e;
}

void SlotTrajectory::evaluate(std::size_t i, Axis& a, std::uint32_t n) const noexcept {
  const AxisConst k = axis_const(ref_->axis[i], D_[i]);
  const std::uint64_t nn = std::uint64_t{n} * n;
  a.s = add128(add128(k.p0, mul128(k.v, n)), mul128(k.h, nn));               // S(n) = P0 + V n + H n^2
  a.ds = add128(k.v, mul128(k.h, 2u * std::uint64_t{n} + 1u));               // dS(n) = V + H (2n + 1)
  a.w = add96(round_fix96(mul128(k.v, ref_->rate_hz)), mul96(a.h2r, n));    // W(n) = R V + 2 H R n, modulo 2^96
}

SlotSample SlotTrajectory::sample(std::uint32_t n) noexcept {
  const bool next = have_ && n == n_ + 1u && n != 0u;  // tick 0 (also after the wrap): closed form
  const bool same = have_ && n == n_;
  for (std::size_t i = 0; i < 2; ++i) {
    Axis& a = ax_[i];
    if (next) {
      a.s = add128(a.s, a.ds);
      a.ds = add128(a.ds, a.h2);
      a.w = add96(a.w, a.h2r);
    } else if (!same) {
      evaluate(i, a, n);
    }
  }
  n_ = n;
  have_ = true;
  // Every field given: no zero-initialisation of the result first (a memset per call).
  return SlotSample{{SlotAxis{fx::Pos::from_raw(round_q32(ax_[0].s)), fx::Vel::from_raw(round_q16(ax_[0].w)), ax_[0].a},
                     SlotAxis{fx::Pos::from_raw(round_q32(ax_[1].s)), fx::Vel::from_raw(round_q16(ax_[1].w)), ax_[1].a}}};
}

SlotSample SlotTrajectory::closed_form(std::uint32_t n) const noexcept {
  SlotSample out;
  for (std::size_t i = 0; i < 2; ++i) {
    Axis a = ax_[i];
    evaluate(i, a, n);
    out.axis[i].p = fx::Pos::from_raw(round_q32(a.s));
    out.axis[i].v = fx::Vel::from_raw(round_q16(a.w));
    out.axis[i].a = a.a;
  }
  return out;
}

}  // namespace fc
