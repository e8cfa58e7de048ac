// Flatness transform: see flatness.hpp and docs/control.md, "Flatness transform".
#include "control/flatness.hpp"

#include "control/wide_int.hpp"
#include "fixed/fixed_math.hpp"

namespace fc {

InvSqrt inv_sqrt_q32(std::uint64_t X) noexcept {
  const fx::MantExp m = fx::rsqrt(X == 0 ? 1u : X, 32);
  return InvSqrt{static_cast<std::int64_t>(m.mant), static_cast<int>(m.exp) + 45};
}

TransformResult FlatnessTransform::step(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept {
  TransformResult r;
  const std::int64_t ax = vx.raw, ay = vy.raw;
  const std::uint64_t X = static_cast<std::uint64_t>(ax * ax) + static_cast<std::uint64_t>(ay * ay);  // Q32
  const std::uint64_t vmin2 = static_cast<std::uint64_t>(static_cast<std::int64_t>(cfg_.v_min.raw) * cfg_.v_min.raw);
  fx::MantExp inv{};  // 1/v = mant * 2^exp
  if (X >= vmin2 && X > 0) {
    inv = fx::rsqrt(X, 32);  // X = v^2 in Q32 (up to 2^63: the unsigned overload)
    c_ = fx::mul<30>(vx, inv);
    s_ = fx::mul<30>(vy, inv);
    r.v = fx::Vel::from_raw(fx::sat32(fx::shift_round64(ax * c_.raw + ay * s_.raw, 30)));
  } else {
    inv = fx::rsqrt(vmin2 > 0 ? vmin2 : 1u, 32);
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
  // omega = num 2^-46 * mant 2^exp in Q16: num * mant / 2^(30 - exp); 30 - exp in [44, 77]
  fx::Rate om = fx::Rate::from_raw(fx::sat32(detail::mul_shift_u32(cw - su, inv.mant, 30 - inv.exp)));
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
