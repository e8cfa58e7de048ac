// Reference trajectory evaluation: see reference.hpp and docs/control.md.
#include "control/reference.hpp"

#include "control/wide_int.hpp"

namespace fc {

namespace {
std::int32_t sat32_64(std::int64_t v) noexcept { return fx::sat32(v); }
}  // namespace

RefAxisSample reference_axis(const RefAxisConfig& cfg, std::uint32_t rate_hz, std::uint32_t n) noexcept {
  using detail::mul_u;
  using detail::shr_round_sat;
  const std::uint64_t nn = static_cast<std::uint64_t>(n) * n;          // < 2^64
  const std::uint64_t nr = static_cast<std::uint64_t>(n) * rate_hz;    // < 2^46
  const std::uint64_t rr = static_cast<std::uint64_t>(rate_hz) * rate_hz;
  const int fv = cfg.v_frac;
  const int fa = cfg.a_frac;

  RefAxisSample s;
  // p = x0 + V n + A n^2 / 2 : the /2 is one more fraction bit.
  const std::int64_t pv = shr_round_sat(mul_u(cfg.v_tick, n), fv - fx::Pos::frac_bits);
  const std::int64_t pa = shr_round_sat(mul_u(cfg.a_tick, nn), fa + 1 - fx::Pos::frac_bits);
  s.p = cfg.x0.plus(fx::Pos::from_raw(pv)).plus(fx::Pos::from_raw(pa));
  // v = V R + A n R
  const std::int64_t vv = shr_round_sat(mul_u(cfg.v_tick, rate_hz), fv - fx::Vel::frac_bits);
  const std::int64_t va = shr_round_sat(mul_u(cfg.a_tick, nr), fa - fx::Vel::frac_bits);
  s.v = fx::Vel::from_raw(sat32_64(fx::add_sat64(vv, va)));
  // a = A R^2
  s.a = fx::Accel::from_raw(sat32_64(shr_round_sat(mul_u(cfg.a_tick, rr), fa - fx::Accel::frac_bits)));
  return s;
}

}  // namespace fc
