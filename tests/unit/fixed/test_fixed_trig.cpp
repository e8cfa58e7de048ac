// atan2, sincos and angle wrapping against long-double references.
// Error bounds are derived in docs/numerics.md ("atan2", "sincos"); in units of 2^-30:
//   atan2 : atan(2^-30) + 29 * (sqrt(2)/2) / (1.118 * 2^30) * 2^30 + 0.5 (input halving)
//           + 1 (rounding to Q2.29) + 0.26 (wrap by 2*kPi)             = 21.1
//   sincos: atan(2^-30) + 0.14 (gain constant) + 30 * (sqrt(2)/2) * 1.0415 / 2
//           + 0.5 (rounding to Q1.30)                                   = 12.69 LSB of Unit
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "fixed/host_convert.hpp"
#include "fixed_test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

constexpr long double kPiL = std::numbers::pi_v<long double>;
constexpr double kAtan2BoundRad = 21.1 / 1073741824.0;  // 21.1 * 2^-30 = 1.965e-8 rad
constexpr double kSinCosBoundLsb = 12.69;               // LSB of Unit (2^-30)

/// Angle difference a - b reduced to (-pi, pi] (both in radians).
long double angle_diff(long double a, long double b) {
  long double d = std::fmod(a - b, 2.0L * kPiL);
  if (d > kPiL) d -= 2.0L * kPiL;
  if (d <= -kPiL) d += 2.0L * kPiL;
  return d;
}

long double to_rad(fx::Angle a) { return std::ldexp(static_cast<long double>(a.raw), -29); }

std::int32_t rounded_angle_raw(long double rad) { return static_cast<std::int32_t>(std::llround(std::ldexp(rad, 29))); }

}  // namespace

TEST_GROUP(FixedTrig){};

TEST(FixedTrig, PiConstantsAreCorrectlyRounded) {
  CHECK(std::fabs(static_cast<long double>(fx::kPiQ61) - std::ldexp(kPiL, 61)) <= 1.0L);
  CHECK(std::fabs(static_cast<long double>(fx::kPiQ60) - std::ldexp(kPiL, 60)) <= 1.0L);
  CHECK_EQUAL(rounded_angle_raw(kPiL), fx::kPi.raw);
  CHECK_EQUAL(rounded_angle_raw(kPiL / 2), fx::kHalfPi.raw);
  CHECK_EQUAL(fx::kPiQ60 >> 31, fx::kPi.raw);  // the three are consistent
}

TEST(FixedTrig, Atan2ExactOnAxesAndDiagonals) {
  const std::int32_t mags[] = {1, 2, 3, 1 << 16, 46341, INT32_MAX};
  for (std::int32_t m : mags) {
    CHECK_EQUAL(0, fx::atan2_raw(0, m).raw);
    CHECK_EQUAL(fx::kPi.raw, fx::atan2_raw(0, -m).raw);
    CHECK_EQUAL(fx::kHalfPi.raw, fx::atan2_raw(m, 0).raw);
    CHECK_EQUAL(-fx::kHalfPi.raw, fx::atan2_raw(-m, 0).raw);
    CHECK_EQUAL(rounded_angle_raw(kPiL / 4), fx::atan2_raw(m, m).raw);
    CHECK_EQUAL(rounded_angle_raw(3 * kPiL / 4), fx::atan2_raw(m, -m).raw);
    CHECK_EQUAL(-rounded_angle_raw(3 * kPiL / 4), fx::atan2_raw(-m, -m).raw);
    CHECK_EQUAL(-rounded_angle_raw(kPiL / 4), fx::atan2_raw(-m, m).raw);
  }
  CHECK_EQUAL(0, fx::atan2_raw(0, 0).raw);  // documented: atan2(0, 0) = 0
  CHECK_EQUAL(fx::kPi.raw, fx::atan2_raw(0, INT32_MIN).raw);
  CHECK_EQUAL(-fx::kHalfPi.raw, fx::atan2_raw(INT32_MIN, 0).raw);
  CHECK_EQUAL(-rounded_angle_raw(3 * kPiL / 4), fx::atan2_raw(INT32_MIN, INT32_MIN).raw);
  CHECK(fx::atan2(fx::host::to_q<16>(1.0), fx::host::to_q<16>(1.0)) == fx::Angle::from_raw(rounded_angle_raw(kPiL / 4)));
}

TEST(FixedTrig, Atan2AgainstLongDouble) {
  auto g = fxtest::rng_for("atan2");
  fxtest::MaxErr e{"atan2", "rad", 0, 0, 0, 0};
  auto check = [&](std::int32_t y, std::int32_t x) {
    const fx::Angle a = fx::atan2_raw(y, x);
    CHECK(a.raw > -fx::kPi.raw && a.raw <= fx::kPi.raw);
    const long double ref = std::atan2(static_cast<long double>(y), static_cast<long double>(x));
    e.add(static_cast<double>(std::fabs(angle_diff(to_rad(a), ref))), y, x);
  };
  // All four quadrants, axes and near-axes at extreme magnitudes.
  const std::int32_t edge[] = {0, 1, -1, 2, -2, 3, INT32_MAX, INT32_MIN, INT32_MIN + 1, INT32_MAX - 1, 65536, -65536, 46341};
  for (std::int32_t y : edge)
    for (std::int32_t x : edge) check(y, x);
  for (int i = 0; i < fxtest::kSamples; ++i) {
    // (a) independent log-uniform magnitudes: extreme ratios and tiny vectors.
    check(fxtest::log_uniform_raw32(g), fxtest::log_uniform_raw32(g));
    // (b) log-uniform radius, uniform angle.
    const double r = fxtest::log_uniform(g, 1.0, 2147483647.0);
    const double th = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(g);
    check(static_cast<std::int32_t>(std::lround(r * std::sin(th))), static_cast<std::int32_t>(std::lround(r * std::cos(th))));
  }
  e.print(kAtan2BoundRad);
  std::printf("[fixed tests] atan2 max error = %.3f LSB of Angle (2^-29 rad)\n", e.max * 536870912.0);
  CHECK(e.max <= kAtan2BoundRad);
}

TEST(FixedTrig, Atan2SymmetriesHoldExactly) {
  auto g = fxtest::rng_for("atan2-sym");
  for (int i = 0; i < fxtest::kSamples / 4; ++i) {
    const std::int32_t y = fxtest::log_uniform_raw32(g) / 2;  // room to double
    const std::int32_t x = fxtest::log_uniform_raw32(g) / 2;
    const fx::Angle a = fx::atan2_raw(y, x);
    // Scaling by 2 is exact in the normalisation: identical result.
    CHECK_EQUAL(a.raw, fx::atan2_raw(2 * y, 2 * x).raw);
    // Mirror about the x axis negates (except at +pi, which has no negative twin).
    if (y != 0 && a.raw != fx::kPi.raw) CHECK_EQUAL(-a.raw, fx::atan2_raw(-y, x).raw);
  }
}

TEST(FixedTrig, SinCosAgainstLongDouble) {
  auto g = fxtest::rng_for("sincos");
  fxtest::MaxErr e{"sincos", "LSB of Unit", 0, 0, 0, 0};
  auto check = [&](std::int32_t raw) {
    const fx::CosSin cs = fx::sincos(fx::Angle::from_raw(raw));
    const long double th = std::ldexp(static_cast<long double>(raw), -29);
    CHECK(cs.cos.raw <= (1 << 30) && cs.cos.raw >= -(1 << 30));
    CHECK(cs.sin.raw <= (1 << 30) && cs.sin.raw >= -(1 << 30));
    e.add(static_cast<double>(std::fabs(std::ldexp(std::cos(th), 30) - cs.cos.raw)), raw, 0);
    e.add(static_cast<double>(std::fabs(std::ldexp(std::sin(th), 30) - cs.sin.raw)), raw, 1);
  };
  const std::int32_t q = fx::kHalfPi.raw;
  const std::int32_t edge[] = {0, 1, -1, q, -q, q / 2, q / 2 + 1, -q / 2, 3 * (q / 2), 3 * (q / 2) + 1, 5 * (q / 2), 5 * (q / 2) + 1,
                               -5 * (q / 2) - 1, fx::kPi.raw, -fx::kPi.raw, INT32_MAX, INT32_MIN, INT32_MIN + 1};
  for (std::int32_t raw : edge) check(raw);
  for (int i = 0; i < fxtest::kSamples; ++i) check(fxtest::any_raw32(g));
  CHECK(fx::sincos(fx::Angle::zero()).cos == fx::Unit::one());
  CHECK(fx::sincos(fx::Angle::zero()).sin == fx::Unit::zero());
  e.print(kSinCosBoundLsb);
  CHECK(e.max <= kSinCosBoundLsb);
}

// atan2(sincos(theta)) = theta: the sincos component error (<= 12.69 LSB of Unit each,
// at most sqrt(2) * 12.69 * 2^-30 rad of direction) plus the atan2 bound.
TEST(FixedTrig, Atan2OfSinCosRoundTrips) {
  auto g = fxtest::rng_for("roundtrip");
  fxtest::MaxErr e{"atan2(sincos(t)) - t", "rad", 0, 0, 0, 0};
  const double bound = kAtan2BoundRad + std::sqrt(2.0) * kSinCosBoundLsb / 1073741824.0;
  for (int i = 0; i < fxtest::kSamples; ++i) {
    const fx::Angle t = fx::Angle::from_raw(fxtest::any_raw32(g));
    const fx::CosSin cs = fx::sincos(t);
    const fx::Angle back = fx::atan2(cs.sin, cs.cos);
    e.add(static_cast<double>(std::fabs(angle_diff(to_rad(back), to_rad(t)))), t.raw);
  }
  e.print(bound);
  CHECK(e.max <= bound);
}

TEST(FixedTrig, WrapAngleIsExactAndInRange) {
  auto g = fxtest::rng_for("wrap");
  const std::int64_t two_pi = 2 * std::int64_t{fx::kPi.raw};
  auto in_range = [](fx::Angle a) { return a.raw > -fx::kPi.raw && a.raw <= fx::kPi.raw; };
  auto congruent = [&](std::int64_t a, std::int64_t b) { return (a - b) % two_pi == 0; };
  for (int i = 0; i < fxtest::kSamples; ++i) {
    const fx::Angle a = fx::Angle::from_raw(fxtest::any_raw32(g));
    const fx::Angle b = fx::Angle::from_raw(fxtest::any_raw32(g));
    const fx::Angle w = fx::wrap_angle(a);
    CHECK(in_range(w) && congruent(w.raw, a.raw));
    const fx::Angle s = fx::angle_add(a, b);
    CHECK(in_range(s) && congruent(s.raw, std::int64_t{a.raw} + b.raw));
    const fx::Angle d = fx::angle_sub(a, b);
    CHECK(in_range(d) && congruent(d.raw, std::int64_t{a.raw} - b.raw));
  }
  CHECK(fx::wrap_angle(fx::kPi) == fx::kPi);
  CHECK(fx::wrap_angle(-fx::kPi) == fx::kPi);
  CHECK(fx::wrap_angle(fx::Angle::from_raw(fx::kPi.raw + 1)).raw == -fx::kPi.raw + 1);
  CHECK(fx::angle_sub(fx::Angle::from_raw(-fx::kPi.raw + 10), fx::Angle::from_raw(fx::kPi.raw - 10)).raw == 20);
}

TEST(FixedTrig, NumericLimitsDescribeQ) {
  using L = std::numeric_limits<fx::Q<16>>;
  CHECK(L::is_specialized);
  CHECK(L::is_signed && !L::is_integer && L::is_exact && L::is_bounded && !L::is_modulo);
  CHECK(L::lowest() == fx::Q<16>::min());
  CHECK(L::max() == fx::Q<16>::max());
  CHECK(L::min() == fx::Q<16>::lsb());
  CHECK(L::epsilon() == fx::Q<16>::lsb());
  CHECK_EQUAL(1 << 15, L::round_error().raw);
  CHECK_EQUAL(1, std::numeric_limits<fx::Q<0>>::round_error().raw);
  CHECK_EQUAL(31, L::digits);
  CHECK(L::round_style == std::round_to_nearest);
}
