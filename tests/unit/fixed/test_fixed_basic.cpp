// Basic Q-format arithmetic: saturation, rounding, narrowing of absolute positions.
#include <CppUTest/TestHarness.h>

#include <cstdint>

#include "fixed/fixed.hpp"
#include "fixed/host_convert.hpp"

using fx::Q;

TEST_GROUP(FixedBasic){};

TEST(FixedBasic, AddSaturatesAtBothEnds) {
  CHECK(fx::Dist::max() + fx::Dist::lsb() == fx::Dist::max());
  CHECK(fx::Dist::min() - fx::Dist::lsb() == fx::Dist::min());
  CHECK(-fx::Dist::min() == fx::Dist::max());
}

TEST(FixedBasic, MultiplyRoundsHalfUpAndSaturates) {
  const auto a = fx::host::to_q<16>(1.5);
  const auto b = fx::host::to_q<16>(-2.25);
  DOUBLES_EQUAL(-3.375, fx::host::to_double(a * b), 0.0);
  CHECK(fx::Dist::max() * fx::Dist::max() == fx::Dist::max());
  CHECK(fx::Dist::max() * fx::Dist::min() == fx::Dist::min());
  // 1 LSB * 0.5 = half an LSB rounds up to 1 LSB; -half rounds to 0.
  CHECK_EQUAL(1, (fx::Dist::lsb() * fx::host::to_q<16>(0.5)).raw);
  CHECK_EQUAL(0, ((-fx::Dist::lsb()) * fx::host::to_q<16>(0.5)).raw);
}

TEST(FixedBasic, PositionDifferenceKeepsResolutionFarFromOrigin) {
  // 5e5 units out (the accelerating reference after 1000 TU) two points 0.1 apart.
  const fx::Pos a = fx::host::to_pos(500000.1);
  const fx::Pos b = fx::host::to_pos(500000.0);
  DOUBLES_EQUAL(0.1, fx::host::to_double(fx::delta<16>(a, b)), 1.0 / 65536.0);
  // A vehicle at 130 m/s for 24 h is 1.12e7 m out: representable, difference exact.
  const fx::Pos c = fx::host::to_pos(130.0 * 86400.0 + 0.25);
  const fx::Pos d = fx::host::to_pos(130.0 * 86400.0);
  DOUBLES_EQUAL(0.25, fx::host::to_double(fx::delta<16>(c, d)), 0.0);
}

TEST(FixedBasic, PositionDifferenceSaturatesInsteadOfWrapping) {
  const fx::Pos far = fx::Pos::from_raw(INT64_MAX);
  const fx::Pos near = fx::Pos::from_raw(INT64_MIN);
  CHECK(fx::delta<16>(far, near) == fx::Dist::max());
  CHECK(fx::delta<16>(near, far) == fx::Dist::min());
}
