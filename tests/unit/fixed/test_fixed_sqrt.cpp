// Square roots, hypot, reciprocal square root and unit vectors against exact integer
// criteria and long-double references. Bounds: docs/numerics.md.
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "fixed/host_convert.hpp"
#include "fixed_test_support.hpp"

#include <CppUTest/TestHarness.h>

using fxtest::i128;
using fxtest::u128;

namespace {

/// r == round-half-up(sqrt(x * 2^s)) exactly: (2r - 1)^2 <= 4 x 2^s < (2r + 1)^2,
/// written without fractions for either sign of s.
bool is_rounded_sqrt(std::uint64_t x, int s, std::uint64_t r) {
  const u128 lhs = static_cast<u128>(x) << (s >= 0 ? s + 2 : 2);
  const u128 scale = static_cast<u128>(1) << (s >= 0 ? 0 : -s);
  const u128 lo = r == 0 ? 0 : static_cast<u128>(2 * r - 1) * (2 * r - 1) * scale;
  const u128 hi = static_cast<u128>(2 * r + 1) * (2 * r + 1) * scale;
  return lo <= lhs && lhs < hi;
}

/// The exact rounded root, saturated to INT32_MAX, by search around the long-double value.
std::int64_t ref_rounded_sqrt(std::uint64_t x, int s) {
  const long double v = std::sqrt(std::ldexp(static_cast<long double>(x), s));
  if (v > 2147483647.5L + 1.0L) return INT32_MAX;
  std::uint64_t r = static_cast<std::uint64_t>(std::llround(v));
  for (int k = 0; k < 4 && !is_rounded_sqrt(x, s, r); ++k) {
    // long double is exact to < 2^-30 LSB here; one step either way suffices.
    if (is_rounded_sqrt(x, s, r + 1)) {
      ++r;
    } else if (r > 0 && is_rounded_sqrt(x, s, r - 1)) {
      --r;
    }
  }
  return r > INT32_MAX ? INT32_MAX : static_cast<std::int64_t>(r);
}

std::vector<std::uint64_t> sqrt_edge_inputs() {
  std::vector<std::uint64_t> v = {0, 1, 2, 3, 4, 5, 8, 9, 15, 16, 17, 0xFFFFFFFFull, 0x100000000ull,
                                  0xFFFFFFFE00000001ull,  // (2^32 - 1)^2
                                  0xFFFFFFFE00000000ull, 0xFFFFFFFE00000002ull, 0xFFFFFFFFFFFFFFFFull,
                                  0x8000000000000000ull, 0x7FFFFFFFFFFFFFFFull, 0x4000000000000000ull,
                                  0x3FFFFFFFFFFFFFFFull};
  for (int b = 0; b < 64; ++b) {
    const std::uint64_t p = std::uint64_t{1} << b;
    v.push_back(p);
    v.push_back(p - 1);
    v.push_back(p + 1);
  }
  return v;
}

}  // namespace

TEST_GROUP(FixedSqrt){};

// isqrt is specified exact: the bound is 0 (floor), checked with 128-bit squares.
TEST(FixedSqrt, IsqrtIsTheExactFloorEverywhere) {
  auto g = fxtest::rng_for("isqrt");
  fxtest::MaxErr e{"isqrt - floor(sqrt(x))", "units", 0, 0, 0, 0};
  auto is_floor = [](std::uint64_t x, std::uint64_t r) {
    return static_cast<u128>(r) * r <= x && x < static_cast<u128>(r + 1) * (r + 1);
  };
  auto check = [&](std::uint64_t x) {
    const std::uint64_t r = fx::isqrt(x);
    CHECK_TEXT(is_floor(x, r), "isqrt is not the floor");
    // Independent reference: the long-double root, truncated, then fixed by at most one step.
    std::uint64_t ref = static_cast<std::uint64_t>(std::sqrt(static_cast<long double>(x)));
    if (!is_floor(x, ref)) ref = is_floor(x, ref - 1) ? ref - 1 : ref + 1;
    e.add(std::fabs(static_cast<double>(r) - static_cast<double>(ref)), static_cast<long long>(x));
  };
  for (std::uint64_t x : sqrt_edge_inputs()) check(x);
  for (int i = 0; i < fxtest::kSamples; ++i) {
    check(fxtest::log_uniform_bits(g, 1, 64));
    // Around perfect squares, where a floor is easiest to get wrong.
    const std::uint64_t n = fxtest::log_uniform_bits(g, 1, 32);
    const std::uint64_t n2 = n * n;
    check(n2);
    check(n2 - 1);
    if (n < 0xFFFFFFFFull) check(n2 + 2 * n);
  }
  e.print(0.0);
  CHECK(e.max == 0.0);
}

// Q<F> sqrt: correctly rounded, i.e. |error| <= 0.5 LSB, for every format.
template <int F>
static void check_sqrt_q(const char* name) {
  auto g = fxtest::rng_for(name);
  fxtest::MaxErr e{name, "LSB", 0, 0, 0, 0};
  auto check = [&](std::int32_t raw) {
    const fx::Q<F> r = fx::sqrt(fx::Q<F>::from_raw(raw));
    if (raw <= 0) {
      CHECK_EQUAL(0, r.raw);
      return;
    }
    const std::uint64_t x = static_cast<std::uint64_t>(raw);
    CHECK_TEXT(is_rounded_sqrt(x, F, static_cast<std::uint64_t>(r.raw)), "sqrt not correctly rounded");
    const long double ref = std::sqrt(std::ldexp(static_cast<long double>(raw), F));
    e.add(static_cast<double>(std::fabs(ref - r.raw)), raw);
  };
  for (std::int32_t raw : {0, 1, 2, 3, 4, INT32_MAX, INT32_MAX - 1, -1, INT32_MIN, 1 << F, (1 << F) - 1}) check(raw);
  for (int i = 0; i < fxtest::kSamples; ++i) check(static_cast<std::int32_t>(fxtest::log_uniform_bits(g, 1, 31)));
  e.print(0.5);
  CHECK(e.max <= 0.5 + 1e-9);
}

TEST(FixedSqrt, SqrtQ16IsCorrectlyRounded) { check_sqrt_q<16>("sqrt Q15.16"); }
TEST(FixedSqrt, SqrtQ30IsCorrectlyRounded) { check_sqrt_q<30>("sqrt Q1.30"); }
TEST(FixedSqrt, SqrtQ29IsCorrectlyRounded) { check_sqrt_q<29>("sqrt Q2.29"); }
TEST(FixedSqrt, SqrtQ0IsCorrectlyRounded) { check_sqrt_q<0>("sqrt Q31.0"); }

TEST(FixedSqrt, SqrtOfNegativeIsZeroAndKnownValuesAreExact) {
  CHECK_EQUAL(0, fx::sqrt(fx::host::to_q<16>(-4.0)).raw);
  CHECK(fx::sqrt(fx::host::to_q<16>(4.0)) == fx::host::to_q<16>(2.0));
  CHECK(fx::sqrt(fx::host::to_q<16>(2.25)) == fx::host::to_q<16>(1.5));
  CHECK(fx::sqrt(fx::Unit::one()) == fx::Unit::one());
  CHECK(fx::sqrt(fx::host::to_q<30>(0.25)) == fx::host::to_q<30>(0.5));
}

// sqrt<R>(Wide<F>) for even, odd, positive and negative shifts 2R - F, with saturation.
template <int R, int F>
static void check_sqrt_wide(const char* name) {
  auto g = fxtest::rng_for(name);
  fxtest::MaxErr e{name, "LSB", 0, 0, 0, 0};
  constexpr int s = 2 * R - F;
  auto check = [&](std::int64_t raw) {
    const fx::Q<R> r = fx::sqrt<R>(fx::Wide<F>::from_raw(raw));
    if (raw <= 0) {
      CHECK_EQUAL(0, r.raw);
      return;
    }
    const std::int64_t ref = ref_rounded_sqrt(static_cast<std::uint64_t>(raw), s);
    CHECK_EQUAL_TEXT(ref, static_cast<std::int64_t>(r.raw), "sqrt(Wide) differs from the exact rounded root");
    if (ref < INT32_MAX) {
      const long double v = std::sqrt(std::ldexp(static_cast<long double>(raw), s));
      e.add(static_cast<double>(std::fabs(v - r.raw)), raw);
    }
  };
  for (std::int64_t raw : {std::int64_t{0}, std::int64_t{1}, std::int64_t{2}, std::int64_t{-5}, INT64_MAX, INT64_MIN,
                           INT64_MAX - 1, std::int64_t{1} << 62, (std::int64_t{1} << 62) - 1})
    check(raw);
  for (int i = 0; i < fxtest::kSamples / 4; ++i) check(static_cast<std::int64_t>(fxtest::log_uniform_bits(g, 1, 63)));
  e.print(0.5);
  CHECK(e.max <= 0.5 + 1e-9);
}

TEST(FixedSqrt, SqrtWideExactForAllShifts) {
  check_sqrt_wide<16, 32>("sqrt Wide<32> -> Q16 (s=0)");
  check_sqrt_wide<30, 60>("sqrt Wide<60> -> Q30 (s=0)");
  check_sqrt_wide<20, 32>("sqrt Wide<32> -> Q20 (s=+8)");
  check_sqrt_wide<16, 33>("sqrt Wide<33> -> Q16 (s=-1)");
  check_sqrt_wide<10, 32>("sqrt Wide<32> -> Q10 (s=-12)");
  check_sqrt_wide<10, 31>("sqrt Wide<31> -> Q10 (s=-11)");
  check_sqrt_wide<30, 31>("sqrt Wide<31> -> Q30 (s=+29)");
  check_sqrt_wide<0, 62>("sqrt Wide<62> -> Q0 (s=-62)");
}

// hypot: exact rounding of sqrt(a^2 + b^2) on raw values, saturating only beyond max().
TEST(FixedSqrt, HypotIsCorrectlyRoundedAndSaturates) {
  auto g = fxtest::rng_for("hypot");
  fxtest::MaxErr e{"hypot Vel", "LSB", 0, 0, 0, 0};
  auto check = [&](std::int32_t a, std::int32_t b) {
    const fx::Vel r = fx::hypot(fx::Vel::from_raw(a), fx::Vel::from_raw(b));
    const std::uint64_t s = static_cast<std::uint64_t>(std::int64_t{a} * a) + static_cast<std::uint64_t>(std::int64_t{b} * b);
    const std::int64_t ref = ref_rounded_sqrt(s, 0);
    CHECK_EQUAL(ref, static_cast<std::int64_t>(r.raw));
    if (ref < INT32_MAX) e.add(static_cast<double>(std::fabs(std::hypot(static_cast<long double>(a), static_cast<long double>(b)) - r.raw)), a, b);
  };
  const std::int32_t edge[] = {0, 1, -1, 2, 3, 4, 46340, 46341, INT32_MAX, INT32_MIN, INT32_MIN + 1, 1 << 16, -(1 << 16)};
  for (std::int32_t a : edge)
    for (std::int32_t b : edge) check(a, b);
  for (int i = 0; i < fxtest::kSamples; ++i) check(fxtest::log_uniform_raw32(g), fxtest::log_uniform_raw32(g));
  CHECK(fx::hypot(fx::host::to_q<16>(3.0), fx::host::to_q<16>(-4.0)) == fx::host::to_q<16>(5.0));
  CHECK(fx::hypot(fx::Vel::min(), fx::Vel::min()) == fx::Vel::max());
  CHECK(fx::hypot(fx::Vel::max(), fx::Vel::zero()) == fx::Vel::max());
  CHECK(fx::hypot(fx::Vel::lsb(), fx::Vel::zero()) == fx::Vel::lsb());
  e.print(0.5);
  CHECK(e.max <= 0.5 + 1e-9);
}

// rsqrt: mantissa within 1.7502 LSB (relative 1.7502 * 2^-30) of exact, over the whole
// 64-bit input range and any fraction-bit count. Derivation: docs/numerics.md.
static constexpr double kRsqrtBoundLsb = 1.7502;

static double rsqrt_err_lsb(fx::MantExp r, long double exact) {
  // |mant - exact / 2^exp| in mantissa LSB.
  return static_cast<double>(std::fabs(static_cast<long double>(r.mant) - std::ldexp(exact, -r.exp)));
}

TEST(FixedSqrt, RsqrtRelativeErrorOverTheFullRange) {
  auto g = fxtest::rng_for("rsqrt");
  fxtest::MaxErr e{"rsqrt(u64, frac)", "LSB of mant", 0, 0, 0, 0};
  auto check = [&](std::uint64_t x, int frac) {
    const fx::MantExp r = fx::rsqrt(x, frac);
    CHECK(r.mant >= (1u << 30) && r.mant <= (1u << 31));
    const long double exact = 1.0L / std::sqrt(std::ldexp(static_cast<long double>(x), -frac));
    e.add(rsqrt_err_lsb(r, exact), static_cast<long long>(x), frac);
  };
  for (std::uint64_t x : sqrt_edge_inputs())
    if (x != 0)
      for (int frac : {0, 1, 32, 33, -7, 60}) check(x, frac);
  for (int i = 0; i < fxtest::kSamples; ++i)
    check(fxtest::log_uniform_bits(g, 1, 64), std::uniform_int_distribution<int>(-70, 70)(g));
  const fx::MantExp inf = fx::rsqrt(0, 32);
  CHECK_EQUAL(fx::kMantExpInfinity, inf.exp);
  CHECK(fx::to_q<16>(inf) == fx::Dist::max());
  e.print(kRsqrtBoundLsb);
  CHECK(e.max <= kRsqrtBoundLsb);
}

// The flatness-transform use: 1/v for v = |(vx, vy)| from 1e-3 to 46341 (and down to 1 LSB).
TEST(FixedSqrt, RsqrtOfVelocitySumOfSquares) {
  auto g = fxtest::rng_for("rsqrt-vel");
  fxtest::MaxErr e{"rsqrt(vx^2+vy^2) relative", "x 2^-30", 0, 0, 0, 0};
  fxtest::MaxErr eq{"to_q<16>(1/v), v >= 2^-15", "LSB", 0, 0, 0, 0};
  auto check = [&](fx::Vel vx, fx::Vel vy) {
    fx::Wide<32> w{};
    w.mac(vx, vx).mac(vy, vy);
    const fx::MantExp inv = fx::rsqrt(w);
    const long double x = fx::host::to_double(vx);
    const long double y = fx::host::to_double(vy);
    const long double v2 = x * x + y * y;
    if (v2 == 0.0L) {
      CHECK_EQUAL(fx::kMantExpInfinity, inv.exp);
      return;
    }
    const long double exact = 1.0L / std::sqrt(v2);
    const long double got = std::ldexp(static_cast<long double>(inv.mant), inv.exp);
    e.add(static_cast<double>(std::fabs(got / exact - 1.0L) * 0x1p30L), vx.raw, vy.raw);
    const fx::Q<16> q = fx::to_q<16>(inv);
    if (exact < 32767.0L) {
      eq.add(static_cast<double>(std::fabs(std::ldexp(static_cast<long double>(q.raw), -16) - exact) * 65536.0L), vx.raw,
             vy.raw);
    }
  };
  for (int i = 0; i < fxtest::kSamples; ++i) {
    const double v = fxtest::log_uniform(g, 1e-3, 46341.0);
    const double th = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(g);
    check(fx::host::to_q<16>(v * std::cos(th)), fx::host::to_q<16>(v * std::sin(th)));
  }
  const fx::Vel edge[] = {fx::Vel::zero(), fx::Vel::lsb(), -fx::Vel::lsb(), fx::Vel::max(), fx::Vel::min(),
                          fx::host::to_q<16>(1e-3), fx::host::to_q<16>(46340.0)};
  for (fx::Vel a : edge)
    for (fx::Vel b : edge) check(a, b);
  // v = 46341 (both components at -32768) and v = 1 LSB.
  fx::Wide<32> big{};
  big.mac(fx::Vel::min(), fx::Vel::min()).mac(fx::Vel::min(), fx::Vel::min());
  DOUBLES_EQUAL(1.0 / (32768.0 * std::sqrt(2.0)), std::ldexp(static_cast<double>(fx::rsqrt(big).mant), fx::rsqrt(big).exp),
                1e-9 / 46341.0);
  e.print(kRsqrtBoundLsb);
  // mant >= 2^30, so 1.7502 LSB of mant is a relative error <= 1.7502 * 2^-30.
  CHECK(e.max <= kRsqrtBoundLsb);
  // to_q<16>: one rounding (0.5 LSB) of a value with relative error 1.7502 * 2^-30, value < 2^15:
  // 0.5 + 1.7502 * 2^-30 * 2^15 * 2^16 = 0.5 + 1.7502 * 2 = 4.0004 LSB.
  eq.print(4.0004);
  CHECK(eq.max <= 4.0004);
}

// unit_vector: each component one rounding (0.5 LSB) of x * inv with inv relatively
// within 1.7502 * 2^-30, |x / v| <= 1: 0.5 + 1.7502 = 2.2502 LSB of Unit.
TEST(FixedSqrt, UnitVectorComponents) {
  auto g = fxtest::rng_for("unit_vector");
  fxtest::MaxErr e{"unit_vector", "LSB of Unit", 0, 0, 0, 0};
  auto check = [&](std::int32_t a, std::int32_t b) {
    const fx::CosSin u = fx::unit_vector(fx::Vel::from_raw(a), fx::Vel::from_raw(b));
    if (a == 0 && b == 0) {
      CHECK_EQUAL(0, u.cos.raw);
      CHECK_EQUAL(0, u.sin.raw);
      return;
    }
    const long double h = std::hypot(static_cast<long double>(a), static_cast<long double>(b));
    e.add(static_cast<double>(std::fabs(std::ldexp(static_cast<long double>(a) / h, 30) - u.cos.raw)), a, b);
    e.add(static_cast<double>(std::fabs(std::ldexp(static_cast<long double>(b) / h, 30) - u.sin.raw)), a, b);
  };
  const std::int32_t edge[] = {0, 1, -1, 2, INT32_MAX, INT32_MIN, 46341};
  for (std::int32_t a : edge)
    for (std::int32_t b : edge) check(a, b);
  for (int i = 0; i < fxtest::kSamples; ++i) check(fxtest::log_uniform_raw32(g), fxtest::log_uniform_raw32(g));
  e.print(2.2502);
  CHECK(e.max <= 2.2502);
}
