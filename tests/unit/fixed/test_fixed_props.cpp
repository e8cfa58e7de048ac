// Property tests of fixed.hpp: every saturating operation against an exact 128-bit
// reference (clamp of the exact rounded result) over random raw values, half of them
// uniform over all bit patterns (saturation) and half log-uniform (rounding of small
// values). Run under the host-sanitize preset, these also prove that no operation
// reaches signed-overflow or shift undefined behaviour on the sampled inputs.
// Bound: 0 (the operations are specified exactly: round half up, then saturate).
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "fixed/host_convert.hpp"
#include "fixed_test_support.hpp"

#include <CppUTest/TestHarness.h>

using fxtest::clamp32;
using fxtest::clamp64;
using fxtest::i128;
using fxtest::round_shift;

namespace {

std::int32_t raw32(std::mt19937_64& g) { return (g() & 1u) != 0 ? fxtest::any_raw32(g) : fxtest::log_uniform_raw32(g); }

std::int64_t raw64(std::mt19937_64& g) {
  if ((g() & 1u) != 0) return fxtest::any_raw64(g);
  const std::int64_t m = static_cast<std::int64_t>(fxtest::log_uniform_bits(g, 1, 63));
  return (g() & 1u) != 0 ? -m : m;
}

/// Exact reference of shift_round64 (any shift).
std::int64_t ref_shift(std::int64_t v, int s) {
  if (s > 0) return clamp64(round_shift(v, s > 100 ? 100 : s));
  if (s < -64) return v == 0 ? 0 : (v > 0 ? INT64_MAX : INT64_MIN);
  return clamp64(round_shift(v, s));
}

constexpr int kN = fxtest::kSamples;

}  // namespace

TEST_GROUP(FixedProps){};

TEST(FixedProps, Saturating64BitHelpers) {
  auto g = fxtest::rng_for("props-64");
  for (int i = 0; i < kN; ++i) {
    const std::int64_t a = raw64(g);
    const std::int64_t b = raw64(g);
    CHECK_EQUAL(clamp64(static_cast<i128>(a) + b), fx::add_sat64(a, b));
    CHECK_EQUAL(clamp64(static_cast<i128>(a) - b), fx::sub_sat64(a, b));
    CHECK_EQUAL(clamp32(a), fx::sat32(a));
    const int s = std::uniform_int_distribution<int>(-70, 70)(g);
    CHECK_EQUAL(ref_shift(a, s), fx::shift_round64(a, s));
  }
  // The extremes that the original v + half formulation got wrong (it saturated first).
  CHECK_EQUAL(std::int64_t{1} << 62, fx::shift_round64(INT64_MAX, 1));
  CHECK_EQUAL(1, fx::shift_round64(std::int64_t{1} << 62, 63));
  CHECK_EQUAL(0, fx::shift_round64(-1, 63));
  CHECK_EQUAL(-1, fx::shift_round64(INT64_MIN, 63));
  CHECK_EQUAL(0, fx::shift_round64(INT64_MIN, 64));
  CHECK_EQUAL(INT64_MIN, fx::shift_round64(-1, -63));
  CHECK_EQUAL(INT64_MAX, fx::shift_round64(1, -63));
}

template <int F>
static void check_q_ops() {
  auto g = fxtest::rng_for("props-q");
  using Qf = fx::Q<F>;
  for (int i = 0; i < kN; ++i) {
    const std::int32_t a = raw32(g);
    const std::int32_t b = raw32(g);
    const Qf qa = Qf::from_raw(a);
    const Qf qb = Qf::from_raw(b);
    CHECK_EQUAL(clamp32(static_cast<i128>(a) + b), (qa + qb).raw);
    CHECK_EQUAL(clamp32(static_cast<i128>(a) - b), (qa - qb).raw);
    CHECK_EQUAL(clamp32(-static_cast<i128>(a)), (-qa).raw);
    CHECK_EQUAL(clamp32(round_shift(static_cast<i128>(a) * b, F)), (qa * qb).raw);
    CHECK_EQUAL(clamp32(a < 0 ? -static_cast<i128>(a) : a), fx::abs(qa).raw);
    const Qf lo = qa < qb ? qa : qb;
    const Qf hi = qa < qb ? qb : qa;
    const std::int32_t c = raw32(g);
    CHECK_EQUAL(c < lo.raw ? lo.raw : (c > hi.raw ? hi.raw : c), fx::clamp(Qf::from_raw(c), lo, hi).raw);
    const int n = std::uniform_int_distribution<int>(-40, 40)(g);
    CHECK_EQUAL(clamp32(round_shift(a, -n)), fx::scale_pow2(qa, n).raw);
    const std::int32_t k = static_cast<std::int32_t>(a) >> std::uniform_int_distribution<int>(0, 31)(g);
    CHECK_EQUAL(clamp32(static_cast<i128>(k) << F), Qf::from_int(k).raw);
    CHECK((qa < qb) == (a < b));
    CHECK((qa == qb) == (a == b));
    // host conversion round trip is exact
    CHECK(fx::host::to_q<F>(fx::host::to_double(qa)) == qa);
  }
  CHECK_EQUAL(INT32_MAX, fx::scale_pow2(Qf::lsb(), std::numeric_limits<int>::max()).raw);
  CHECK_EQUAL(0, fx::scale_pow2(Qf::max(), std::numeric_limits<int>::min()).raw);
}

TEST(FixedProps, QOperationsQ0) { check_q_ops<0>(); }
TEST(FixedProps, QOperationsQ16) { check_q_ops<16>(); }
TEST(FixedProps, QOperationsQ29) { check_q_ops<29>(); }
TEST(FixedProps, QOperationsQ30) { check_q_ops<30>(); }

template <int F, int G>
static void check_as(std::mt19937_64& g) {
  for (int i = 0; i < kN / 4; ++i) {
    const std::int32_t a = raw32(g);
    CHECK_EQUAL(clamp32(round_shift(a, F - G)), fx::Q<F>::from_raw(a).template as<G>().raw);
  }
}

TEST(FixedProps, FormatConversionRoundsAndSaturates) {
  auto g = fxtest::rng_for("props-as");
  check_as<16, 30>(g);
  check_as<30, 16>(g);
  check_as<16, 29>(g);
  check_as<29, 16>(g);
  check_as<0, 30>(g);
  check_as<30, 0>(g);
  check_as<16, 16>(g);
  check_as<29, 30>(g);
}

template <int R, int A, int B>
static void check_mul(std::mt19937_64& g) {
  for (int i = 0; i < kN / 4; ++i) {
    const std::int32_t a = raw32(g);
    const std::int32_t b = raw32(g);
    CHECK_EQUAL(clamp32(round_shift(static_cast<i128>(a) * b, A + B - R)),
                (fx::mul<R>(fx::Q<A>::from_raw(a), fx::Q<B>::from_raw(b))).raw);
  }
}

TEST(FixedProps, MixedFormatMultiply) {
  auto g = fxtest::rng_for("props-mul");
  check_mul<16, 16, 30>(g);
  check_mul<30, 30, 30>(g);
  check_mul<29, 30, 29>(g);
  check_mul<30, 16, 16>(g);
  check_mul<0, 30, 30>(g);
  check_mul<16, 0, 0>(g);
  check_mul<30, 0, 0>(g);  // left shift with saturation
}

template <int F, int A, int B>
static void check_wide(std::mt19937_64& g) {
  for (int i = 0; i < kN / 4; ++i) {
    const std::int64_t w0 = raw64(g);
    const std::int32_t a = raw32(g);
    const std::int32_t b = raw32(g);
    fx::Wide<F> w = fx::Wide<F>::from_raw(w0);
    w.mac(fx::Q<A>::from_raw(a), fx::Q<B>::from_raw(b));
    const std::int64_t after_mac = clamp64(static_cast<i128>(w0) + static_cast<i128>(a) * b);
    CHECK_EQUAL(after_mac, w.raw);
    w.add(fx::Q<A>::from_raw(b));
    const std::int64_t after_add = clamp64(static_cast<i128>(after_mac) + clamp64(round_shift(b, A - F)));
    CHECK_EQUAL(after_add, w.raw);
    CHECK_EQUAL(clamp32(round_shift(after_add, F - 16)), w.template narrow<16>().raw);
    CHECK_EQUAL(clamp32(round_shift(after_add, F - 30)), w.template narrow<30>().raw);
    CHECK_EQUAL(clamp32(round_shift(after_add, F - 0)), w.template narrow<0>().raw);
  }
}

TEST(FixedProps, WideAccumulatorIsExactThenSaturates) {
  auto g = fxtest::rng_for("props-wide");
  check_wide<32, 16, 16>(g);
  check_wide<46, 16, 30>(g);
  check_wide<60, 30, 30>(g);
  check_wide<16, 0, 16>(g);
}

TEST(FixedProps, PositionDeltaAndArithmetic) {
  auto g = fxtest::rng_for("props-pos");
  for (int i = 0; i < kN; ++i) {
    const std::int64_t a = raw64(g);
    const std::int64_t b = raw64(g);
    const fx::Pos pa = fx::Pos::from_raw(a);
    const fx::Pos pb = fx::Pos::from_raw(b);
    const std::int64_t diff = clamp64(static_cast<i128>(a) - b);
    CHECK_EQUAL(clamp32(round_shift(diff, 32 - 16)), fx::delta<16>(pa, pb).raw);
    CHECK_EQUAL(clamp32(round_shift(diff, 32 - 30)), fx::delta<30>(pa, pb).raw);
    CHECK_EQUAL(clamp32(round_shift(diff, 32 - 0)), fx::delta<0>(pa, pb).raw);
    CHECK_EQUAL(diff, pa.minus(pb).raw);
    CHECK_EQUAL(clamp64(static_cast<i128>(a) + b), pa.plus(pb).raw);
    const std::int32_t q = raw32(g);
    CHECK_EQUAL(clamp64(static_cast<i128>(a) + (static_cast<i128>(q) << 16)), pa.plus(fx::Dist::from_raw(q)).raw);
    CHECK_EQUAL(static_cast<std::int64_t>(static_cast<i128>(q) << 16), fx::Pos::from(fx::Dist::from_raw(q)).raw);
    CHECK((pa < pb) == (a < b));
  }
}

// The Cortex-M0 widening multiply of fixed_math (four 16x16 products) against the native one.
TEST(FixedProps, SplitWideningMultiplyIsExact) {
  auto g = fxtest::rng_for("props-umul");
  const std::uint32_t edge[] = {0, 1, 2, 0xFFFFu, 0x10000u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFEu, 0xFFFFFFFFu};
  for (std::uint32_t a : edge)
    for (std::uint32_t b : edge) CHECK_EQUAL(std::uint64_t{a} * b, fx::detail::umul32_split(a, b));
  for (int i = 0; i < kN; ++i) {
    const std::uint32_t a = static_cast<std::uint32_t>(g());
    const std::uint32_t b = static_cast<std::uint32_t>(fxtest::log_uniform_bits(g, 1, 32));
    CHECK_EQUAL(std::uint64_t{a} * b, fx::detail::umul32_split(a, b));
  }
  static_assert(fx::detail::umul32_split(0xFFFFFFFFu, 0xFFFFFFFFu) == 0xFFFFFFFE00000001ull);
}

TEST(FixedProps, HostPositionConversionSaturatesOnlyBeyondTheRange) {
  // The largest double below 2^63 is 2^63 - 1024: representable, so not saturated.
  const double below = std::ldexp(0x1p63 - 1024.0, -32);
  CHECK_EQUAL(INT64_MAX - 1023, fx::host::to_pos(below).raw);
  CHECK_EQUAL(INT64_MAX, fx::host::to_pos(std::ldexp(1.0, 31)).raw);
  CHECK_EQUAL(INT64_MIN, fx::host::to_pos(-std::ldexp(1.0, 31)).raw);
  CHECK_EQUAL(INT64_MIN, fx::host::to_pos(-1e300).raw);
  auto g = fxtest::rng_for("props-to-pos");
  for (int i = 0; i < kN / 4; ++i) {
    // Raw values exactly representable as double (53 significant bits) round-trip.
    const std::int64_t r = raw64(g) >> 11;
    CHECK_EQUAL(r, fx::host::to_pos(fx::host::to_double(fx::Pos::from_raw(r))).raw);
  }
}
