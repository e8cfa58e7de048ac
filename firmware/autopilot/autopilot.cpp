// Aircraft inner loop: see autopilot.hpp and docs/uav.md.
#include "autopilot/autopilot.hpp"

#include "fixed/fixed_math.hpp"

// Unroll a fixed-length loop where products are cheap (not on ARMv6-M).
#if defined(__ARM_ARCH_6M__)
#define FA_UNROLL(n)
#else
#define FA_PRAGMA(x) _Pragma(#x)
#define FA_UNROLL(n) FA_PRAGMA(GCC unroll n)
#endif

namespace fa {

namespace {

/// a * b as int64. On ARMv6-M (no widening multiply) from four 16x16 multiplies inline,
/// as fc::detail::mul32x32 does (GCC would call the generic 64x64 __aeabi_lmul).
[[nodiscard]] constexpr FX_INLINE std::int64_t smul(std::int32_t a, std::int32_t b) noexcept {
#if defined(__ARM_ARCH_6M__)
  const std::int32_t ah = a >> 16, bh = b >> 16;
  const auto al = static_cast<std::int32_t>(static_cast<std::uint32_t>(a) & 0xFFFFu);
  const auto bl = static_cast<std::int32_t>(static_cast<std::uint32_t>(b) & 0xFFFFu);
  const std::int64_t mid = static_cast<std::int64_t>(ah * bl) + static_cast<std::int64_t>(al * bh);
  const auto low = static_cast<std::uint32_t>(al) * static_cast<std::uint32_t>(bl);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::int64_t>(ah * bh)) << 32) +
         static_cast<std::int64_t>(static_cast<std::uint64_t>(mid) << 16) + static_cast<std::int64_t>(low);
#else
  return static_cast<std::int64_t>(a) * b;
#endif
}

/// Q16 difference a - b as Q20 (exact unless it saturates).
[[nodiscard]] constexpr FX_INLINE std::int32_t q16_diff_q20(std::int32_t a, std::int32_t b) noexcept {
  return fx::sat32((static_cast<std::int64_t>(a) - b) * 16);
}

[[nodiscard]] constexpr FX_INLINE std::int64_t clamp64(std::int64_t v, std::int64_t lo, std::int64_t hi) noexcept {
  return v < lo ? lo : (hi < v ? hi : v);
}

constexpr std::int64_t kTwoPiQ60 = 2 * fx::kPiQ60;  // 7.2e18 < 2^63

}  // namespace

ApConfigError AutopilotConfig::validate() const noexcept {
  if (rate_hz < 1 || rate_hz > 10000) return ApConfigError::RateOutOfRange;
  if (period.raw <= 0) return ApConfigError::BadPeriod;
  if (surface_max.raw <= 0) return ApConfigError::BadLimits;
  if (throttle_min.raw < 0 || throttle_max.raw > fx::Unit::one().raw || !(throttle_min < throttle_max)) {
    return ApConfigError::BadLimits;
  }
  if (!(v_cmd_min < v_cmd_max)) return ApConfigError::BadLimits;
  for (const ApValue& x : xi_max) {
    if (x.raw < 0) return ApConfigError::BadIntegrator;
  }
  // The bound that makes step()'s plain 64-bit sums exact: per control, the sum of the
  // |raw| gains it uses below 2^32, so |sum of products| < 2^31 * 2^32 = 2^63 for any
  // int32 operands (every partial sum too).
  const auto mag = [](ApGain g) { return static_cast<std::uint64_t>(g.raw < 0 ? -static_cast<std::int64_t>(g.raw) : g.raw); };
  for (std::size_t i = 0; i < kInputs; ++i) {
    std::uint64_t l1 = mag(n[i][oV]) + mag(n[i][oH]);
    for (const ApGain& g : kx[i]) l1 += mag(g);
    for (const ApGain& g : kxi[i]) l1 += mag(g);
    if (l1 >= (std::uint64_t{1} << 32)) return ApConfigError::GainsTooLarge;
  }
  return ApConfigError::Ok;
}

ApConfigError Autopilot::configure(const AutopilotConfig& cfg) noexcept {
  const ApConfigError e = cfg.validate();
  if (e != ApConfigError::Ok) return e;
  cfg_ = cfg;
  configured_ = true;
  reset(cfg.speed_trim, fx::Angle::zero());
  return ApConfigError::Ok;
}

void Autopilot::reset(fx::Vel v_cmd, fx::Angle psi_cmd) noexcept {
  v_cmd_ = clamp64(static_cast<std::int64_t>(v_cmd.raw) * 65536, static_cast<std::int64_t>(cfg_.v_cmd_min.raw) * 65536,
                   static_cast<std::int64_t>(cfg_.v_cmd_max.raw) * 65536);
  psi_cmd_ = static_cast<std::int64_t>(fx::wrap_angle(psi_cmd).raw) * (std::int64_t{1} << 31);
  h_cmd_ = cfg_.h_ref;
  xi_ = {};
}

AutopilotOutput Autopilot::step(const AutopilotInput& in) noexcept {
  AutopilotOutput out;
  if (!configured_) {
    out.flags = kApUnconfigured;
    return out;
  }
  const AutopilotConfig& c = cfg_;

  // 1. commands
  v_cmd_ = fx::add_sat64(v_cmd_, fx::shift_round64(smul(in.v_dot.raw, c.period.raw), 14));  // Q46 -> Q32
  const std::int64_t vmin = static_cast<std::int64_t>(c.v_cmd_min.raw) * 65536;
  const std::int64_t vmax = static_cast<std::int64_t>(c.v_cmd_max.raw) * 65536;
  if (v_cmd_ < vmin || v_cmd_ > vmax) {
    out.flags |= kVcmdClamped;
    v_cmd_ = clamp64(v_cmd_, vmin, vmax);
  }
  // omega T: Q24 x Q30 = Q54 -> Q60 (saturating shift, then saturating sum)
  psi_cmd_ = fx::add_sat64(psi_cmd_, fx::shift_round64(smul(in.omega.raw, c.period.raw), -6));
  // |psi_cmd_| <= 2^63 = 8 rad in Q3.60 < 3 pi: one step of 2 pi wraps it
  if (psi_cmd_ > fx::kPiQ60) psi_cmd_ -= kTwoPiQ60;
  if (psi_cmd_ <= -fx::kPiQ60) psi_cmd_ += kTwoPiQ60;
  const fx::Angle psi_cmd = fx::Angle::from_raw(fx::sat32(fx::shift_round64(psi_cmd_, 31)));
  const std::int32_t vcmd_q16 = fx::sat32(fx::shift_round64(v_cmd_, 16));

  // 2. perturbation state and set point, Q20
  std::array<std::int32_t, kStates> x{};
  x[sU] = q16_diff_q20(in.u.raw, c.u_trim.raw);
  x[sV] = q16_diff_q20(in.v.raw, 0);
  x[sW] = q16_diff_q20(in.w.raw, c.w_trim.raw);
  x[sP] = in.p.as<20>().raw;
  x[sQ] = in.q.as<20>().raw;
  x[sR] = in.r.as<20>().raw;
  x[sPhi] = in.phi.as<20>().raw;
  x[sTheta] = fx::Angle::from_raw(fx::sat32(static_cast<std::int64_t>(in.theta.raw) - c.theta_trim.raw)).as<20>().raw;
  x[sPsi] = fx::angle_sub(in.psi, psi_cmd).as<20>().raw;
  x[sH] = q16_diff_q20(in.h.raw, c.h_ref.raw);
  const std::int32_t ys_v = fx::sat32(fx::shift_round64(fx::sub_sat64(v_cmd_, static_cast<std::int64_t>(c.speed_trim.raw) * 65536), 12));
  const std::int32_t ys_h = q16_diff_q20(h_cmd_.raw, c.h_ref.raw);
  std::array<std::int32_t, kOutputs> xi{};
  for (std::size_t j = 0; j < kOutputs; ++j) xi[j] = fx::sat32(fx::shift_round64(xi_[j], 12));  // Q32 -> Q20

  // 3-4. du = N y* - Kx x - Kxi xi (Q24 x Q20 = Q44), controls = trim + du. Plain
  // int64 sums: validate()'s gain bound keeps every partial sum below 2^63 (header), so
  // they equal the saturating sums they replaced (2026-12-18) bit for bit.
  // The feedback terms are summed as Kx x + Kxi xi and subtracted once: on ARMv7E-M each
  // product is then one SMLAL (an `acc -= a * b` is a SMULL, SUBS and SBC), and the 14
  // of a control are unrolled there (three instructions each, no loop); ARMv6-M, whose
  // product is a dozen instructions, keeps the loops (code size).
  for (std::size_t i = 0; i < kInputs; ++i) {
    std::int64_t fb = 0;
    FA_UNROLL(10)
    for (std::size_t j = 0; j < kStates; ++j) fb += smul(c.kx[i][j].raw, x[j]);
    FA_UNROLL(4)
    for (std::size_t j = 0; j < kOutputs; ++j) fb += smul(c.kxi[i][j].raw, xi[j]);
    const std::int64_t acc = smul(c.n[i][oV].raw, ys_v) + smul(c.n[i][oH].raw, ys_h) - fb;
    if (i < 3) {
      const std::int64_t d = fx::add_sat64(c.surface_trim[i].raw, fx::shift_round64(acc, 15));  // Q44 -> Q29
      const std::int64_t lim = c.surface_max.raw;
      if (d > lim || d < -lim) out.flags |= static_cast<std::uint8_t>(1u << i);
      out.surface[i] = fx::Angle::from_raw(static_cast<std::int32_t>(clamp64(d, -lim, lim)));
    } else {
      const std::int64_t d = fx::add_sat64(c.throttle_trim.raw, fx::shift_round64(acc, 14));  // Q44 -> Q30
      if (d > c.throttle_max.raw || d < c.throttle_min.raw) out.flags |= kSatDt;
      out.throttle = fx::Unit::from_raw(static_cast<std::int32_t>(clamp64(d, c.throttle_min.raw, c.throttle_max.raw)));
    }
  }

  // 5. integrators of the output errors (Q20 x Q30 = Q50 -> Q32)
  const std::array<std::int32_t, kOutputs> err{
      fx::sat32(fx::shift_round64(fx::sub_sat64(static_cast<std::int64_t>(in.speed.raw) * 65536, v_cmd_), 12)),
      fx::angle_sub(in.course, psi_cmd).as<20>().raw,
      x[sV],
      q16_diff_q20(in.h.raw, h_cmd_.raw),
  };
  for (std::size_t j = 0; j < kOutputs; ++j) {
    const std::int64_t lim = static_cast<std::int64_t>(c.xi_max[j].raw) * 4096;
    xi_[j] = clamp64(fx::add_sat64(xi_[j], fx::shift_round64(smul(err[j], c.period.raw), 18)), -lim, lim);
  }

  out.v_cmd = fx::Vel::from_raw(vcmd_q16);
  out.psi_cmd = psi_cmd;
  return out;
}

}  // namespace fa
