// Reference trajectory of the formation (paper Sec. III and VI.A), per axis
//   x_r(t) = x0 + v0 t + a t^2 / 2,   evaluated at t = n / R  (n = tick, R = rate in Hz).
//
// Representation (chosen so that every node computes bit-identical samples from the
// shared tick, with no division and no floating point):
//   V = v0 / R   (units per tick)    stored as an int64 mantissa with `v_frac` fraction bits
//   A = a / R^2  (units per tick^2)  stored as an int64 mantissa with `a_frac` fraction bits
//   p(n) = x0 + V n + A n^2 / 2
//   v(n) = (V + A n) R                (the exact time derivative of p at t = n/R)
//   a    = A R^2                      (the exact second derivative)
// Each term is formed exactly in 128 bits (fc::detail::I128) and rounded once into the
// output format (p: Q31.32 per term, v and a: Q15.16 per term), so p, v and a are the
// exact values of one and the same polynomial up to <= 1 LSB of the output format.
// The only approximation is the host-side quantisation of V and A (relative 2^-61 for
// the largest mantissa the host picks; see design::make_reference), identical on
// every node. See docs/control.md, "Reference trajectory".
//
// Range: n < 2^32 (497 days at 100 Hz). The mantissas satisfy |V|, |A| < 2^62, so
// |A| n^2 < 2^126 and no intermediate overflows; results saturate at the Pos/Q16
// limits (Pos: +-2.1e9 units, e.g. 5e5 DU after 1000 TU, 1.1e7 m after 24 h at 130 m/s).
// Cost per axis and sample: 4 wide multiplies (16 32x32 products), no division.
#pragma once

#include <array>
#include <cstdint>

#include "fixed/fixed.hpp"

namespace fc {

/// One axis of the reference polynomial (see the header comment for the meaning).
struct RefAxisConfig {
  fx::Pos x0{};              ///< position at tick 0
  std::int64_t v_tick{0};    ///< V = v0 / R, units per tick, `v_frac` fraction bits
  std::int64_t a_tick{0};    ///< A = a / R^2, units per tick^2, `a_frac` fraction bits
  std::int8_t v_frac{32};    ///< in [32, 120]
  std::int8_t a_frac{32};    ///< in [32, 120]
};

enum class ReferenceError : std::uint8_t {
  Ok = 0,
  RateOutOfRange,      ///< rate_hz must be in [1, 10000]
  FracOutOfRange,      ///< v_frac / a_frac outside [32, 120]
  MantissaTooLarge,    ///< |v_tick| or |a_tick| >= 2^62
};

struct ReferenceConfig {
  std::uint32_t rate_hz{100};          ///< control rate R (ticks per time unit)
  std::array<RefAxisConfig, 2> axis{};  ///< [0] = x, [1] = y

  /// Range checks of the contract above. Cost: a few compares.
  [[nodiscard]] constexpr ReferenceError validate() const noexcept {
    if (rate_hz < 1 || rate_hz > 10000) return ReferenceError::RateOutOfRange;
    constexpr std::int64_t lim = std::int64_t{1} << 62;
    for (const auto& a : axis) {
      if (a.v_frac < 32 || a.v_frac > 120 || a.a_frac < 32 || a.a_frac > 120) return ReferenceError::FracOutOfRange;
      if (a.v_tick >= lim || a.v_tick <= -lim || a.a_tick >= lim || a.a_tick <= -lim) {
        return ReferenceError::MantissaTooLarge;
      }
    }
    return ReferenceError::Ok;
  }
};

/// Reference position, velocity and acceleration on one axis at one tick.
struct RefAxisSample {
  fx::Pos p{};
  fx::Vel v{};
  fx::Accel a{};
};

/// Both axes; index 0 = x, 1 = y.
struct RefSample {
  std::array<RefAxisSample, 2> axis{};
};

/// Evaluate one axis at tick n (pure function; see the header comment for exactness).
/// Precondition: cfg passed ReferenceConfig::validate() (rate_hz given separately).
[[nodiscard]] RefAxisSample reference_axis(const RefAxisConfig& cfg, std::uint32_t rate_hz, std::uint32_t n) noexcept;

/// The formation reference: a validated configuration and a pure `sample(tick)`.
class Reference {
 public:
  /// Store `cfg` if it validates; otherwise keep the previous one and return the error.
  ReferenceError configure(const ReferenceConfig& cfg) noexcept {
    const ReferenceError e = cfg.validate();
    if (e == ReferenceError::Ok) cfg_ = cfg;
    return e;
  }
  [[nodiscard]] const ReferenceConfig& config() const noexcept { return cfg_; }
  /// Sample both axes at tick n. Cost: two reference_axis() calls.
  [[nodiscard]] RefSample sample(std::uint32_t n) const noexcept {
    RefSample s;
    s.axis[0] = reference_axis(cfg_.axis[0], cfg_.rate_hz, n);
    s.axis[1] = reference_axis(cfg_.axis[1], cfg_.rate_hz, n);
    return s;
  }

 private:
  ReferenceConfig cfg_{};
};

}  // namespace fc
