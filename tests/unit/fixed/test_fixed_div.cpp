// Division without a divider: udiv64_32 against the host's exact 64-bit division, and
// recip / div against exact 128-bit round-half-up references. All are specified exact,
// so the bound is 0 LSB from the exact rounded value (0.5 LSB from the real quotient).
#include <cmath>
#include <cstdint>
#include <random>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "fixed/host_convert.hpp"
#include "fixed_test_support.hpp"

#include <CppUTest/TestHarness.h>

using fxtest::i128;

namespace {

i128 floor_div(i128 a, i128 b) {
  i128 q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

/// round-half-up(n / d) saturated to int32, d != 0: floor(n/d + 1/2) = floor((2n + d) / (2d)).
std::int32_t ref_div_round(i128 n, i128 d) { return fxtest::clamp32(floor_div(2 * n + d, 2 * d)); }

}  // namespace

TEST_GROUP(FixedDiv){};

TEST(FixedDiv, Udiv64By32MatchesExactDivision) {
  auto g = fxtest::rng_for("udiv");
  long checked = 0;
  auto check = [&](std::uint64_t n, std::uint32_t d) {
    const fx::UDiv r = fx::udiv64_32(n, d);
    if (d == 0 || n / d > 0xFFFFFFFFull) {
      CHECK_FALSE(r.ok);
      return;
    }
    CHECK(r.ok);
    CHECK_EQUAL(n / d, static_cast<std::uint64_t>(r.quot));
    CHECK_EQUAL(n % d, static_cast<std::uint64_t>(r.rem));
    ++checked;
  };
  const std::uint32_t ds[] = {1, 2, 3, 5, 7, 0x7FFFFFFF, 0x80000000u, 0x80000001u, 0xFFFFFFFFu, 0xFFFFFFFEu, 65535, 65536, 65537};
  for (std::uint32_t d : ds) {
    const std::uint64_t top = std::uint64_t{d} << 32;  // first n whose quotient needs 33 bits
    const std::uint64_t ns[] = {0, 1, std::uint64_t{d} - 1, d, top - 1, top, top + 1, top - d, 0xFFFFFFFFFFFFFFFFull};
    for (std::uint64_t n : ns)
      check(n, d);
    check(0, 0);
    check(12345, 0);
  }
  for (int i = 0; i < fxtest::kSamples; ++i) {
    const std::uint32_t d = static_cast<std::uint32_t>(fxtest::log_uniform_bits(g, 1, 32));
    // Mostly quotients that fit (n < d * 2^32), some that do not.
    const int nb = std::uniform_int_distribution<int>(1, 64)(g);
    check(fxtest::log_uniform_bits(g, 1, nb), d);
    const std::uint64_t q = fxtest::log_uniform_bits(g, 1, 32);
    const std::uint64_t r = fxtest::uniform_u64(g, 0, d - 1);
    if (q < (std::uint64_t{1} << 32)) check(q * d + r, d);  // exact quotient known: remainders at both ends
    check(q * d, d);
  }
  std::printf("\n[fixed tests] udiv64_32: %ld exact quotients checked, max error 0\n", checked);
  CHECK(checked > fxtest::kSamples);
}

template <int F>
static void check_recip(const char* name) {
  auto g = fxtest::rng_for(name);
  fxtest::MaxErr e{name, "LSB", 0, 0, 0, 0};
  const i128 n = static_cast<i128>(1) << (2 * F);
  auto check = [&](std::int32_t raw) {
    const fx::Q<F> r = fx::recip(fx::Q<F>::from_raw(raw));
    if (raw == 0) {
      CHECK(r == fx::Q<F>::max());
      return;
    }
    const std::int32_t ref = ref_div_round(n, raw);
    CHECK_EQUAL(ref, r.raw);
    if (ref != INT32_MAX && ref != INT32_MIN) {
      e.add(static_cast<double>(std::fabs(std::ldexp(1.0L / raw, 2 * F) - r.raw)), raw);
    }
  };
  for (std::int32_t raw : {0, 1, -1, 2, -2, 3, -3, INT32_MAX, INT32_MIN, INT32_MIN + 1, 1 << F, -(1 << F), (1 << F) + 1})
    check(raw);
  for (int i = 0; i < fxtest::kSamples; ++i) check(fxtest::log_uniform_raw32(g));
  e.print(0.5);
  CHECK(e.max <= 0.5 + 1e-9);
}

TEST(FixedDiv, RecipQ16IsCorrectlyRoundedAndSaturates) {
  check_recip<16>("recip Q15.16");
  // |x| <= 2 LSB: 1/x >= 32768 saturates; 3 LSB gives 21845.33 -> exact rounding.
  CHECK(fx::recip(fx::Q<16>::from_raw(2)) == fx::Q<16>::max());
  CHECK(fx::recip(fx::Q<16>::from_raw(-2)) == fx::Q<16>::min());  // -32768 is representable
  CHECK(fx::recip(fx::Q<16>::from_raw(-1)) == fx::Q<16>::min());
  CHECK(fx::recip(fx::host::to_q<16>(4.0)) == fx::host::to_q<16>(0.25));
  CHECK(fx::recip(fx::host::to_q<16>(-0.5)) == fx::host::to_q<16>(-2.0));
}
TEST(FixedDiv, RecipQ30IsCorrectlyRounded) { check_recip<30>("recip Q1.30"); }
TEST(FixedDiv, RecipQ20IsCorrectlyRounded) { check_recip<20>("recip Q11.20"); }
TEST(FixedDiv, RecipQ0IsCorrectlyRounded) {
  check_recip<0>("recip Q31.0");
  // 1/2 rounds half up to 1, -1/2 rounds half up to 0.
  CHECK_EQUAL(1, fx::recip(fx::Q<0>::from_raw(2)).raw);
  CHECK_EQUAL(0, fx::recip(fx::Q<0>::from_raw(-2)).raw);
}

template <int R, int A, int B>
static void check_div(const char* name) {
  auto g = fxtest::rng_for(name);
  fxtest::MaxErr e{name, "LSB", 0, 0, 0, 0};
  constexpr int s = R + B - A;
  auto check = [&](std::int32_t a, std::int32_t b) {
    const fx::Q<R> r = fx::div<R>(fx::Q<A>::from_raw(a), fx::Q<B>::from_raw(b));
    if (b == 0) {
      CHECK_EQUAL(a > 0 ? INT32_MAX : (a < 0 ? INT32_MIN : 0), r.raw);
      return;
    }
    const i128 n = static_cast<i128>(a) * (static_cast<i128>(1) << s);
    const std::int32_t ref = ref_div_round(n, b);
    CHECK_EQUAL(ref, r.raw);
    if (ref != INT32_MAX && ref != INT32_MIN) {
      e.add(static_cast<double>(std::fabs(std::ldexp(static_cast<long double>(a) / b, s) - r.raw)), a, b);
    }
  };
  const std::int32_t edge[] = {0, 1, -1, 2, -2, 3, INT32_MAX, INT32_MIN, INT32_MIN + 1, 1 << 16, 46341};
  for (std::int32_t a : edge)
    for (std::int32_t b : edge) check(a, b);
  for (int i = 0; i < fxtest::kSamples; ++i) check(fxtest::log_uniform_raw32(g), fxtest::log_uniform_raw32(g));
  e.print(0.5);
  CHECK(e.max <= 0.5 + 1e-9);
}

TEST(FixedDiv, DivSameFormatIsCorrectlyRounded) { check_div<16, 16, 16>("div Q16/Q16 -> Q16"); }
TEST(FixedDiv, DivToCoefIsCorrectlyRounded) { check_div<30, 16, 16>("div Q16/Q16 -> Q30"); }
TEST(FixedDiv, DivMixedFormatsIsCorrectlyRounded) { check_div<16, 30, 16>("div Q30/Q16 -> Q16"); }
TEST(FixedDiv, DivIntegerIsCorrectlyRounded) { check_div<0, 0, 0>("div Q0/Q0 -> Q0"); }

TEST(FixedDiv, DivKnownValues) {
  CHECK(fx::div(fx::host::to_q<16>(1.0), fx::host::to_q<16>(3.0)) == fx::host::to_q<16>(1.0 / 3.0));
  CHECK(fx::div(fx::host::to_q<16>(-7.5), fx::host::to_q<16>(2.5)) == fx::host::to_q<16>(-3.0));
  CHECK(fx::div(fx::Dist::max(), fx::Dist::lsb()) == fx::Dist::max());
  CHECK(fx::div(fx::Dist::min(), fx::Dist::lsb()) == fx::Dist::min());
  CHECK(fx::div(fx::Dist::min(), -fx::Dist::one()) == fx::Dist::max());  // +32768 saturates
  CHECK(fx::div(fx::Dist::zero(), fx::Dist::zero()) == fx::Dist::zero());
  CHECK(fx::div(fx::Dist::one(), fx::Dist::zero()) == fx::Dist::max());
  CHECK(fx::div(-fx::Dist::one(), fx::Dist::zero()) == fx::Dist::min());
}
