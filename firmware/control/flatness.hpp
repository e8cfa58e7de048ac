// Differential-flatness transform, paper Eqs. (2), (10), (11), with command limits.
//
// From the flat-space inputs (u, w) = (x'', y'') and the velocity (vx, vy) (measured or
// estimated) to the unicycle inputs:
//   v = |(vx, vy)|, c = vx / v, s = vy / v,
//   v_dot = c u + s w,   omega = (c w - s u) / v
// then |v_dot| <= a_max and |omega| <= omega_max by clamping (flags say which was
// active).
//
// Low speed (the transform is singular at v = 0): while v < v_min the last valid
// direction (c, s) is kept and v_min is used in the omega division, so nothing ever
// divides by zero and omega stays bounded by |(u, w)| / v_min before the clamp. The
// direction before the first valid sample is (c0, s0) from the configuration.
//
// Numerics (no division, no floating point): v^2 = vx^2 + vy^2 exact in 64 bits (Q32);
// 1/v from a normalised reciprocal square root in 32-bit products (rsqrt_norm: count
// leading zeros, a 96-entry uint16 table, two Newton steps; relative error <= 2^-25,
// far below the outputs' resolution);
// c, s in Q1.30; v_dot rounded once from a 64-bit sum; omega = (c w - s u) / v from the
// lateral acceleration narrowed to Q7.24 (saturating at +-128 units/s^2: larger values
// take an exact 64x32-bit path) times 1/v, rounded once.
// Cost (measured, target.step_bench "FlatnessTransform::step alone"): 177 instructions
// on Cortex-M4F, 558 on Cortex-M0+; 16 widening products (15 on ARMv6-M for v_min < 1).
#pragma once

#include <cstdint>

#include "control/formats.hpp"
#include "fixed/fixed.hpp"

namespace fc {

struct TransformConfig {
  fx::Accel a_max{};     ///< |v_dot| limit (> 0); paper: 1.2 DU/TU^2
  fx::Rate omega_max{};  ///< |omega| limit (> 0), rad per time unit; paper: pi/2 rad/TU
  fx::Vel v_min{};       ///< low-speed threshold (> 0)
  fx::Unit c0{};         ///< initial direction cos(psi0)
  fx::Unit s0{};         ///< initial direction sin(psi0)
};

/// Bits of TransformResult::flags (and ControllerOutput::flags).
enum LimitFlag : std::uint8_t {
  kAccelLimited = 1u << 0,   ///< |v_dot| was clamped to a_max
  kOmegaLimited = 1u << 1,   ///< |omega| was clamped to omega_max
  kLowSpeed = 1u << 2,       ///< v < v_min: kept direction, v_min in the division
};

struct TransformResult {
  fx::Accel v_dot{};
  fx::Rate omega{};
  fx::Unit c{}, s{};        ///< direction used
  fx::Vel v{};              ///< speed used in the division (>= v_min)
  std::uint8_t flags{0};    ///< LimitFlag bits
};

/// 1/sqrt(X / 2^32) = (y / 2^30) * 2^(k - 15) for X > 0 (X in Q32). Kept for API
/// stability (golden vectors use it); a thin wrapper of fx::rsqrt(X, 32): y = mant in
/// [2^30, 2^31], k = exp + 45 in [-2, 31]; relative error <= 1.7502 * 2^-30.
/// X == 0 is treated as 1 (never +infinity). Cost: one fx::rsqrt.
struct InvSqrt {
  std::int64_t y{0};
  int k{0};
};
[[nodiscard]] InvSqrt inv_sqrt_q32(std::uint64_t X) noexcept;

/// Normalised reciprocal square root of the transform's hot path:
///   1 / sqrt(X / 2^32) = (y / 2^30) * 2^(half - 16)      for 0 < X < 2^64,
/// y in [2^30, 2^31) (i.e. [1, 2)), half in [0, 31]. Relative error <= 2^-25 (tests:
/// every table interval and 10^7 random X). X == 0 is treated as 1.
/// Cost: clz (on ARMv6-M four compare-and-shift steps), one table read, two Newton
/// steps (4 32x32-bit and 3 16x16-bit multiplies: the first step keeps the table value
/// as 16 bits). Measured inside the transform: FlatnessTransform::step 177 instructions
/// on Cortex-M4F, 558 on Cortex-M0+ (docs/performance.md).
struct RsqrtNorm {
  std::uint32_t y{0};
  std::int32_t half{0};
};
[[nodiscard]] RsqrtNorm rsqrt_norm(std::uint64_t X) noexcept;

class FlatnessTransform {
 public:
  constexpr FlatnessTransform() noexcept = default;
  explicit constexpr FlatnessTransform(const TransformConfig& c) noexcept : cfg_(c), c_(c.c0), s_(c.s0) {}

  /// Back to the configured initial direction.
  constexpr void reset() noexcept {
    c_ = cfg_.c0;
    s_ = cfg_.s0;
  }
  /// One period: (u, w) and velocity -> limited (v_dot, omega). Updates the kept
  /// direction when v >= v_min. Precondition: the config passed validation (v_min > 0).
  TransformResult step(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept;
  /// step(), inline (defined in control/flatness_inline.hpp: include it to call this).
  TransformResult step_inline(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept;

  /// The flat-space input actually applied by a result (inverse transform):
  /// u = c v_dot - s v omega, w = s v_dot + c v omega. Used to feed the observer the
  /// input that the limits let through.
  /// Cost: 5 32x32-bit multiplies (no 64x64 product: on ARMv6-M no library call).
  static void effective_input(const TransformResult& r, fx::Accel& u, fx::Accel& w) noexcept;
  /// effective_input(), inline (control/flatness_inline.hpp).
  static void effective_input_inline(const TransformResult& r, fx::Accel& u, fx::Accel& w) noexcept;

  [[nodiscard]] constexpr const TransformConfig& config() const noexcept { return cfg_; }

 private:
  TransformConfig cfg_{};
  fx::Unit c_{}, s_{};
};

}  // namespace fc
