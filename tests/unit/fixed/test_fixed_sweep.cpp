// Dense sweeps (label "slow"): the rsqrt kernel over every normalised 32-bit mantissa and
// sincos over every Angle raw value, with a stride from FORMATION_SWEEP_STRIDE (defaults
// 61 and 509: 5.3e7 + 8.4e6 evaluations, ~10 s; 1 = exhaustive, about 20 minutes).
//   rsqrt(m, 0) for m in [2^30, 2^32): m64 = m * 2^32 is exact, so the m-rounding term of
//   the rsqrt bound is absent: 0.5 + 0.25 + 0.5 + 0.0002 = 1.2502 LSB (docs/numerics.md).
//   sincos: 12.69 LSB of Unit per component.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"

#include <CppUTest/TestHarness.h>

namespace {

/// FORMATION_SWEEP_STRIDE if set, else the default (long-double sin/cos are slow: the
/// sincos sweep defaults to a coarser stride).
std::int64_t stride(long long fallback) {
  const char* env = std::getenv("FORMATION_SWEEP_STRIDE");
  const long long s = (env != nullptr && *env != '\0') ? std::atoll(env) : fallback;
  return s < 1 ? 1 : s;
}

}  // namespace

TEST_GROUP(FixedSweep){};

TEST(FixedSweep, RsqrtKernelOverEveryMantissa) {
  const std::int64_t step = stride(61);
  long double worst = 0;
  std::uint64_t where = 0;
  long n = 0;
  for (std::uint64_t m = std::uint64_t{1} << 30; m < (std::uint64_t{1} << 32); m += static_cast<std::uint64_t>(step)) {
    const fx::MantExp r = fx::rsqrt(m, 0);
    CHECK_EQUAL(-46, r.exp);
    const long double exact = std::ldexp(1.0L / std::sqrt(static_cast<long double>(m)), 46);
    const long double err = std::fabs(static_cast<long double>(r.mant) - exact);
    if (err > worst) {
      worst = err;
      where = m;
    }
    ++n;
  }
  std::printf("\n[fixed tests] rsqrt kernel sweep (stride %lld, %ld mantissas): max %.6Lf LSB at m = %llu (bound 1.2502)\n",
              static_cast<long long>(step), n, worst, static_cast<unsigned long long>(where));
  CHECK(worst <= 1.2502L);
}

TEST(FixedSweep, SinCosOverEveryAngle) {
  const std::int64_t step = stride(509);
  long double worst = 0;
  std::int64_t where = 0;
  long n = 0;
  for (std::int64_t r = INT32_MIN; r <= INT32_MAX; r += step) {
    const fx::CosSin cs = fx::sincos(fx::Angle::from_raw(static_cast<std::int32_t>(r)));
    const long double th = std::ldexp(static_cast<long double>(r), -29);
    const long double e = std::fmax(std::fabs(std::ldexp(std::cos(th), 30) - cs.cos.raw),
                                    std::fabs(std::ldexp(std::sin(th), 30) - cs.sin.raw));
    if (e > worst) {
      worst = e;
      where = r;
    }
    ++n;
  }
  std::printf("\n[fixed tests] sincos sweep (stride %lld, %ld angles): max %.4Lf LSB at raw %lld (bound 12.69)\n",
              static_cast<long long>(step), n, worst, static_cast<long long>(where));
  CHECK(worst <= 12.69L);
}
