// Reference check: CRC-32/ISO-HDLC over the canonical serialization; golden values were
// computed independently with Python's zlib.crc32 over the same bytes
// (see the comment at each value).
#include <CppUTest/TestHarness.h>

#include <cstdint>

#include "protocol/reference.hpp"

namespace {
proto::ReferenceDesc paper() {
  // The paper's nondimensional reference: x_r = t^2/2 + 0.5 t, 50 Hz.
  proto::ReferenceDesc r;
  r.vx0 = fx::Vel::from_raw(1 << 15);  // 0.5 DU/TU
  r.ax = fx::Accel::from_raw(1 << 16);  // 1 DU/TU^2
  r.period_us = 20000;
  return r;
}
}  // namespace

TEST_GROUP(ProtocolReference){};

TEST(ProtocolReference, Crc32CheckValue) {
  const std::uint8_t s[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  CHECK_EQUAL(0xCBF43926u, proto::Crc32{}.add_bytes(s, sizeof s).value());
  CHECK_EQUAL(0u, proto::Crc32{}.value());
}

TEST(ProtocolReference, GoldenValueOfThePapersReference) {
  // Protocol version 2:
  // python3 -c "import zlib,struct; print(hex(zlib.crc32(b'FRM\x02' +
  //   struct.pack('<qqiiiiIIBB', 0, 0, 1<<15, 0, 1<<16, 0, 0, 20000, 14, 13))))"
  CHECK_EQUAL(0xBDDD7930u, proto::reference_check(paper()));
}

TEST(ProtocolReference, EveryFieldChangesTheCheck) {
  const std::uint32_t base = proto::reference_check(paper());
  proto::ReferenceDesc r = paper();
  r.x0 = fx::Pos::from_raw(1);
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.y0 = fx::Pos::from_raw(std::int64_t{1} << 40);
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.vx0.raw += 1;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.vy0.raw -= 1;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.ax.raw ^= 0x100;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.ay.raw = 7;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.t0_tick = 1;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.period_us = 10000;
  CHECK(proto::reference_check(r) != base);
  r = paper();
  r.scale = proto::DevScale::metre();
  CHECK(proto::reference_check(r) != base);
}
