// The transform's cheaper forms against the forms they replace, bit for bit
// (control/flatness_inline.hpp): the first Newton step on the 16-bit table value, and
// the inline effective input against the fx::mul / shift_round64 formula it replaced.
#include <cstdint>
#include <limits>
#include <random>

#include "control/flatness.hpp"
#include "control/flatness_inline.hpp"
#include "fixed/fixed.hpp"
#include "seed.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

namespace {

using fc::flat_detail::kRsqrtTable;
using fc::flat_detail::newton;
using fc::flat_detail::newton_t16;

/// The effective input as flatness.cpp computed it before (the generic fx::mul, round
/// half up and saturation), with the sums exact in 128 bits (the old int64 sum
/// overflowed at s = v_dot = c = a_lat = INT32_MIN, which UBSan found): the reference the
/// inline form must equal.
__extension__ typedef __int128 Int128;
void effective_input_reference(const fc::TransformResult& r, fx::Accel& u, fx::Accel& w) {
  const fx::Accel a_lat = fx::mul<16>(r.v, r.omega);
  const Int128 c = r.c.raw, s = r.s.raw;
  auto round_sat = [](Int128 v) {
    const Int128 q = (v + (Int128{1} << 29)) >> 30;  // floor(v / 2^30 + 1/2)
    return fx::Accel::from_raw(q > std::numeric_limits<std::int32_t>::max()   ? std::numeric_limits<std::int32_t>::max()
                               : q < std::numeric_limits<std::int32_t>::min() ? std::numeric_limits<std::int32_t>::min()
                                                                             : static_cast<std::int32_t>(q));
  };
  u = round_sat(c * r.v_dot.raw - s * a_lat.raw);
  w = round_sat(s * r.v_dot.raw + c * a_lat.raw);
}

void check_effective_input(std::int32_t vdot, std::int32_t om, std::int32_t c, std::int32_t s, std::int32_t v,
                           long& checked) {
  fc::TransformResult r{fx::Accel::from_raw(vdot), fx::Rate::from_raw(om), fx::Unit::from_raw(c),
                        fx::Unit::from_raw(s), fx::Vel::from_raw(v), 0};
  fx::Accel u0, w0, u1, w1, u2, w2;
  effective_input_reference(r, u0, w0);
  fc::FlatnessTransform::effective_input_inline(r, u1, w1);
  fc::FlatnessTransform::effective_input(r, u2, w2);
  if (u0.raw != u1.raw || w0.raw != w1.raw || u0.raw != u2.raw || w0.raw != w2.raw) {
    std::printf("\n  effective_input(v_dot %d, omega %d, c %d, s %d, v %d): reference (%d, %d), inline (%d, %d), call (%d, %d)",
                vdot, om, c, s, v, u0.raw, w0.raw, u1.raw, w1.raw, u2.raw, w2.raw);
    FAIL("effective_input differs from the reference");
  }
  ++checked;
}

}  // namespace

TEST_GROUP(TransformSteps){};

// newton_t16(m, t) == newton(m, t 2^15) for every table entry over its whole interval of
// m (every 2^9-th m and 2^14 random ones each), and for random t < 2^16, m anywhere.
TEST(TransformSteps, FirstNewtonStepEqualsGeneric) {
  std::mt19937_64 rng(control_test::test_seed("FirstNewtonStepEqualsGeneric"));
  long checked = 0;
  auto check = [&checked](std::uint32_t m, std::uint32_t t) {
    const std::uint32_t a = newton_t16(m, t), b = newton(m, t << 15);
    if (a != b) {
      std::printf("\n  m = %u, t = %u: newton_t16 %u, newton %u", m, t, a, b);
      FAIL("first Newton step differs");
    }
    ++checked;
  };
  for (std::uint32_t i = 0; i < kRsqrtTable.size(); ++i) {
    const std::uint32_t lo = (i + 32u) << 25;
    const std::uint32_t t = kRsqrtTable[i];
    for (std::uint32_t d = 0; d < (1u << 25); d += 1u << 9) check(lo + d, t);
    check(lo + (1u << 25) - 1u, t);
    std::uniform_int_distribution<std::uint32_t> in(0, (1u << 25) - 1u);
    for (int k = 0; k < (1 << 14); ++k) check(lo + in(rng), t);
  }
  std::uniform_int_distribution<std::uint32_t> any;
  for (int k = 0; k < 1000000; ++k) check(any(rng), any(rng) & 0xFFFFu);
  for (std::uint32_t t : {0u, 1u, 0x7FFFu, 0x8000u, 0xFFFFu})
    for (std::uint32_t m : {0u, 1u, 0x40000000u, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu}) check(m, t);
  CHECK(checked > 7000000);
}

// The inline effective input (and the out-of-line one, its wrapper) equals the reference
// on every combination of edge values and on random fields.
TEST(TransformSteps, EffectiveInputEqualsReference) {
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  const std::int32_t edges[] = {kMin, kMin + 1, -(1 << 30), -65536, -1, 0, 1, 32768, 65536, 1 << 30, kMax - 1, kMax};
  long checked = 0;
  for (std::int32_t a : edges)
    for (std::int32_t b : edges)
      for (std::int32_t c : edges)
        for (std::int32_t s : edges)
          for (std::int32_t v : edges) check_effective_input(a, b, c, s, v, checked);
  std::mt19937_64 rng(control_test::test_seed("EffectiveInputEqualsReference"));
  std::uniform_int_distribution<std::int32_t> any(kMin, kMax);
  std::uniform_int_distribution<std::int32_t> unit(-(1 << 30) - 64, (1 << 30) + 64);
  std::uniform_int_distribution<int> shift(0, 31);
  for (int k = 0; k < 2000000; ++k) {
    // half the draws with magnitudes spread over every scale, half uniform
    auto mag = [&](std::int32_t x) { return (k & 1) != 0 ? x : static_cast<std::int32_t>(x >> shift(rng)); };
    check_effective_input(mag(any(rng)), mag(any(rng)), unit(rng), unit(rng), mag(any(rng)), checked);
  }
  CHECK(checked > 2000000);
}

// Both normalisations (CLZ and the ARMv6-M steps) give sh = clz64(X) & ~1 and the top
// word of X << sh, for X at every bit length and random X.
TEST(TransformSteps, NormaliseEvenEqualsShift) {
  std::mt19937_64 rng(control_test::test_seed("NormaliseEvenEqualsShift"));
  long checked = 0;
  auto check = [&checked](std::uint64_t X) {
    const int sh = __builtin_clzll(X) & ~1;
    const auto m = static_cast<std::uint32_t>((X << sh) >> 32);
    const fc::flat_detail::Normalised a = fc::flat_detail::normalise_even_clz(X);
    const fc::flat_detail::Normalised b = fc::flat_detail::normalise_even_steps(X);
    if (a.m != m || a.sh != sh || b.m != m || b.sh != sh) {
      std::printf("\n  X = %llu: shift (%u, %d), clz (%u, %d), steps (%u, %d)", static_cast<unsigned long long>(X), m, sh,
                  a.m, a.sh, b.m, b.sh);
      FAIL("normalisation differs");
    }
    ++checked;
  };
  std::uniform_int_distribution<std::uint64_t> any;
  for (int bits = 1; bits <= 64; ++bits) {
    const std::uint64_t top = std::uint64_t{1} << (bits - 1);
    check(top);
    check(top | (top - 1));
    for (int k = 0; k < 20000; ++k) check(top | (any(rng) & (top - 1)));
  }
  CHECK(checked > 64 * 20000);
}

// The ARMv6-M square (three 16x16 multiplies) equals the plain product for the edge
// values and random words; sq32 is |a|^2 for every int32.
TEST(TransformSteps, Square) {
  std::mt19937_64 rng(control_test::test_seed("TransformSteps.Square"));
  long checked = 0;
  auto check = [&checked](std::uint32_t u) {
    const std::uint64_t want = static_cast<std::uint64_t>(u) * u;
    if (fc::flat_detail::usq32_split(u) != want || fc::flat_detail::usq32(u) != want) {
      std::printf("\n  u = %u", u);
      FAIL("square differs");
    }
    const auto a = static_cast<std::int32_t>(u);
    const auto want_s = static_cast<std::uint64_t>(static_cast<std::int64_t>(a) * a);
    if (fc::flat_detail::sq32(a) != want_s || fc::flat_detail::usq32_split(fx::detail::magnitude(a)) != want_s) {
      std::printf("\n  a = %d", a);
      FAIL("signed square differs");
    }
    ++checked;
  };
  for (std::uint32_t u : {0u, 1u, 0xFFFFu, 0x10000u, 0x7FFFFFFFu, 0x80000000u, 0x80000001u, 0xFFFF0000u, 0xFFFFFFFFu})
    check(u);
  std::uniform_int_distribution<std::uint32_t> any;
  for (int k = 0; k < 4000000; ++k) check(any(rng));
  CHECK(checked > 4000000);
}
