// Flatness transform and its integer reciprocal square root: see flatness.hpp and
// docs/control.md, "Flatness transform".
#include "control/flatness.hpp"

#include "control/wide_int.hpp"

namespace fc {

InvSqrt inv_sqrt_q32(std::uint64_t X) noexcept {
  // Normalise M = X * 4^k into [2^60, 2^62), i.e. m = M / 2^62 in [1/4, 1).
  const int L = 63 - __builtin_clzll(X);
  const int k = (61 - L) >> 1;  // arithmetic shift: floor division
  const std::uint64_t M = k >= 0 ? (X << (2 * k)) : (X >> 2);
  const std::int64_t m30 = static_cast<std::int64_t>(M >> 32);  // Q30, [2^28, 2^30)
  constexpr std::int64_t one = std::int64_t{1} << 30;
  // y0 = 2.31 - 1.35 m: relative error < 16 % on [1/4, 1); Newton y <- y (3 - m y^2) / 2
  // squares it each step (x1.5): 4 steps reach the Q30 rounding floor.
  std::int64_t y = (2480343613LL) - ((1449551462LL * m30) >> 30);  // 2.31, 1.35 in Q30
  for (int i = 0; i < 4; ++i) {
    const std::int64_t y2 = (y * y) >> 30;
    const std::int64_t t = (y2 * m30) >> 30;
    y = (y * (3 * one - t) + (one)) >> 31;
  }
  return InvSqrt{y, k};
}

TransformResult FlatnessTransform::step(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept {
  TransformResult r;
  const std::int64_t ax = vx.raw, ay = vy.raw;
  const std::uint64_t X = static_cast<std::uint64_t>(ax * ax) + static_cast<std::uint64_t>(ay * ay);  // Q32
  const std::uint64_t vmin2 = static_cast<std::uint64_t>(static_cast<std::int64_t>(cfg_.v_min.raw) * cfg_.v_min.raw);
  InvSqrt inv;
  if (X >= vmin2 && X > 0) {
    inv = inv_sqrt_q32(X);
    const int sh = 31 - inv.k;
    c_ = fx::Unit::from_raw(fx::sat32(fx::shift_round64(ax * inv.y, sh)));
    s_ = fx::Unit::from_raw(fx::sat32(fx::shift_round64(ay * inv.y, sh)));
    r.v = fx::Vel::from_raw(fx::sat32(fx::shift_round64(ax * c_.raw + ay * s_.raw, 30)));
  } else {
    inv = inv_sqrt_q32(vmin2 > 0 ? vmin2 : 1u);
    r.v = cfg_.v_min;
    r.flags |= kLowSpeed;
  }
  r.c = c_;
  r.s = s_;
  const std::int64_t cu = static_cast<std::int64_t>(c_.raw) * u.raw;
  const std::int64_t cw = static_cast<std::int64_t>(c_.raw) * w.raw;
  const std::int64_t su = static_cast<std::int64_t>(s_.raw) * u.raw;
  const std::int64_t sw = static_cast<std::int64_t>(s_.raw) * w.raw;
  fx::Accel vdot = fx::Accel::from_raw(fx::sat32(fx::shift_round64(cu + sw, 30)));  // Q46 -> Q16
  fx::Rate om = fx::Rate::from_raw(fx::sat32(detail::mul_shift(cw - su, inv.y, 75 - inv.k)));
  if (vdot > cfg_.a_max) { vdot = cfg_.a_max; r.flags |= kAccelLimited; }
  if (vdot < -cfg_.a_max) { vdot = -cfg_.a_max; r.flags |= kAccelLimited; }
  if (om > cfg_.omega_max) { om = cfg_.omega_max; r.flags |= kOmegaLimited; }
  if (om < -cfg_.omega_max) { om = -cfg_.omega_max; r.flags |= kOmegaLimited; }
  r.v_dot = vdot;
  r.omega = om;
  return r;
}

void FlatnessTransform::effective_input(const TransformResult& r, fx::Accel& u, fx::Accel& w) noexcept {
  const fx::Accel a_lat = fx::mul<16>(r.v, r.omega);  // v * omega
  const std::int64_t c = r.c.raw, s = r.s.raw;
  u = fx::Accel::from_raw(fx::sat32(fx::shift_round64(c * r.v_dot.raw - s * a_lat.raw, 30)));
  w = fx::Accel::from_raw(fx::sat32(fx::shift_round64(s * r.v_dot.raw + c * a_lat.raw, 30)));
}

}  // namespace fc
