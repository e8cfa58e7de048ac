// The aircraft io-bus frames (firmware/protocol/aircraft_io.hpp): round trips within half
// an LSB, clamping reported, and every malformed frame rejected with its reason and the
// output untouched.
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "fixed/host_convert.hpp"
#include "protocol/aircraft_io.hpp"
#include "protocol/secoc.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace air = proto::air;
using proto::DecodeStatus;

namespace {

double lsb(int frac) { return std::ldexp(1.0, -frac); }

}  // namespace

TEST_GROUP(AircraftIo){};

TEST(AircraftIo, IdentifiersUseTheReservedCodesAndParseBack) {
  for (auto k : {air::Kind::attitude, air::Kind::rates, air::Kind::body_vel, air::Kind::alt_track, air::Kind::controls}) {
    for (std::uint8_t v : {std::uint8_t{1}, std::uint8_t{5}, std::uint8_t{63}}) {
      const proto::IdResult id = air::id_of(k, v);
      CHECK(id.ok);
      LONGS_EQUAL(static_cast<unsigned>(k) * 64u + v, id.id);
      const air::ParsedAirId p = air::parse_id(id.id);
      CHECK(p.ok);
      CHECK(p.kind == k);
      LONGS_EQUAL(v, p.vehicle);
      // the formation protocol does not know them: a formation node rejects them
      CHECK(proto::parse_id(id.id).status == proto::IdStatus::unknown_kind);
    }
    CHECK_FALSE(air::id_of(k, 0).ok);
    CHECK_FALSE(air::id_of(k, 64).ok);
  }
  CHECK_FALSE(air::parse_id(9u << 6 | 1).ok);
  // code 10 is the formation bus's AUTH frame (secoc.hpp): no aircraft frame shares its identifiers
  CHECK_FALSE(air::parse_id(std::uint32_t{secoc::auth_function_code} << 6 | 1).ok);
  CHECK(air::first_code > secoc::auth_function_code);
  CHECK_FALSE(air::parse_id(16u << 6 | 1).ok);
  CHECK_FALSE(air::parse_id(11u << 6 | 0).ok);
  CHECK_FALSE(air::parse_id(11u << 6 | 1, true).ok);
  CHECK(air::encode(air::Attitude{0, 0, {}, {}, {}}).status == proto::EncodeStatus::bad_node);
}

TEST(AircraftIo, RoundTripsWithinHalfAnLsb) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ang(-std::numbers::pi, std::numbers::pi), rate(-7.9, 7.9), vel(-60, 60),
      h(-8000, 8000), spd(0, 63.9), surf(-0.99, 0.99), thr(0, 1);
  for (int n = 0; n < 2000; ++n) {
    const auto seq = static_cast<std::uint8_t>(n & 15);
    air::Attitude a{7, seq, fx::host::to_q<29>(ang(rng) * 0.5), fx::host::to_q<29>(ang(rng) * 0.5),
                    fx::host::to_q<29>(ang(rng))};
    proto::EncodeResult e = air::encode(a);
    CHECK(e.ok());
    LONGS_EQUAL(0, e.clamped);
    air::Attitude ad;
    CHECK(air::decode(e.frame, ad) == DecodeStatus::ok);
    LONGS_EQUAL(7, ad.vehicle);
    LONGS_EQUAL(seq, ad.seq);
    DOUBLES_EQUAL(fx::host::to_double(a.psi), fx::host::to_double(ad.psi), lsb(air::att_frac) / 2);
    DOUBLES_EQUAL(fx::host::to_double(a.phi), fx::host::to_double(ad.phi), lsb(air::att_frac) / 2);

    air::Rates r{3, seq, fx::host::to_q<24>(rate(rng)), fx::host::to_q<24>(rate(rng)), fx::host::to_q<24>(rate(rng))};
    air::Rates rd;
    CHECK(air::decode(air::encode(r).frame, rd) == DecodeStatus::ok);
    DOUBLES_EQUAL(fx::host::to_double(r.q), fx::host::to_double(rd.q), lsb(air::rate_frac) / 2);

    air::BodyVel b{3, seq, fx::host::to_q<16>(vel(rng)), fx::host::to_q<16>(vel(rng)), fx::host::to_q<16>(vel(rng))};
    air::BodyVel bd;
    CHECK(air::decode(air::encode(b).frame, bd) == DecodeStatus::ok);
    DOUBLES_EQUAL(fx::host::to_double(b.w), fx::host::to_double(bd.w), lsb(air::vel_frac) / 2);

    air::AltTrack t{3, seq, fx::host::to_q<16>(h(rng)), fx::host::to_q<16>(spd(rng)), fx::host::to_q<29>(ang(rng))};
    air::AltTrack td;
    e = air::encode(t);
    LONGS_EQUAL(0, e.clamped);
    CHECK(air::decode(e.frame, td) == DecodeStatus::ok);
    DOUBLES_EQUAL(fx::host::to_double(t.h), fx::host::to_double(td.h), lsb(air::h_frac) / 2);
    DOUBLES_EQUAL(fx::host::to_double(t.speed), fx::host::to_double(td.speed), lsb(air::speed_frac) / 2);
    DOUBLES_EQUAL(fx::host::to_double(t.course), fx::host::to_double(td.course), lsb(air::course_frac) / 2);

    air::Controls c{3, seq, {fx::host::to_q<29>(surf(rng)), fx::host::to_q<29>(surf(rng)), fx::host::to_q<29>(surf(rng))},
                    fx::host::to_q<30>(thr(rng))};
    air::Controls cd;
    e = air::encode(c);
    LONGS_EQUAL(0, e.clamped);
    CHECK(air::decode(e.frame, cd) == DecodeStatus::ok);
    for (std::size_t i = 0; i < 3; ++i) {
      DOUBLES_EQUAL(fx::host::to_double(c.surface[i]), fx::host::to_double(cd.surface[i]), lsb(air::surface_frac) / 2);
    }
    DOUBLES_EQUAL(fx::host::to_double(c.throttle), fx::host::to_double(cd.throttle), lsb(air::throttle_frac) / 2);
  }
  // the extremes: pi and a full throttle are representable
  air::Attitude a{1, 0, fx::host::to_q<29>(std::numbers::pi), fx::host::to_q<29>(-std::numbers::pi), {}};
  air::Attitude ad;
  const proto::EncodeResult e = air::encode(a);
  LONGS_EQUAL(0, e.clamped);
  CHECK(air::decode(e.frame, ad) == DecodeStatus::ok);
  air::Controls c{1, 0, {}, fx::Unit::from_raw(1 << 30)};
  air::Controls cd;
  CHECK(air::decode(air::encode(c).frame, cd) == DecodeStatus::ok);
  LONGS_EQUAL(1 << 30, cd.throttle.raw);
}

TEST(AircraftIo, OutOfRangeValuesAreClampedAndReported) {
  air::Rates r{2, 0, fx::host::to_q<24>(9.0), fx::host::to_q<24>(-9.0), fx::host::to_q<24>(1.0)};
  proto::EncodeResult e = air::encode(r);
  LONGS_EQUAL(3, e.clamped);
  air::Rates rd;
  CHECK(air::decode(e.frame, rd) == DecodeStatus::ok);
  DOUBLES_EQUAL(8.0, fx::host::to_double(rd.p), 2 * lsb(air::rate_frac));
  DOUBLES_EQUAL(-8.0, fx::host::to_double(rd.q), 2 * lsb(air::rate_frac));
  air::Controls c{2, 0, {fx::host::to_q<29>(1.5), {}, fx::host::to_q<29>(-1.5)}, fx::host::to_q<30>(1.2)};
  e = air::encode(c);
  LONGS_EQUAL(1 | 4 | 8, e.clamped);
  air::Controls cd;
  CHECK(air::decode(e.frame, cd) == DecodeStatus::ok);
  LONGS_EQUAL(1 << 30, cd.throttle.raw);
  air::AltTrack t{2, 0, {}, fx::host::to_q<16>(-1.0), {}};
  e = air::encode(t);
  LONGS_EQUAL(2, e.clamped);
}

TEST(AircraftIo, MalformedFramesAreRejectedWithTheReasonAndNothingWritten) {
  const air::Attitude good{4, 9, fx::host::to_q<29>(0.1), fx::host::to_q<29>(0.05), fx::host::to_q<29>(1.0)};
  const hal::CanFrame f = air::encode(good).frame;
  const air::Attitude sentinel{9, 3, fx::Angle::from_raw(123), {}, {}};
  auto rejects = [&](hal::CanFrame x, DecodeStatus want) {
    air::Attitude out = sentinel;
    CHECK(air::decode(x, out) == want);
    LONGS_EQUAL(9, out.vehicle);
    LONGS_EQUAL(123, out.phi.raw);
  };
  hal::CanFrame x = f;
  x.len = 7;
  rejects(x, DecodeStatus::wrong_length);
  x = f;
  x.extended = true;
  rejects(x, DecodeStatus::not_classical);
  x = f;
  x.remote = true;
  rejects(x, DecodeStatus::not_classical);
  x = f;
  x.id = air::id_of(air::Kind::rates, 4).id;
  rejects(x, DecodeStatus::wrong_kind);
  x = f;
  x.id = 10u << 6;  // vehicle 0
  rejects(x, DecodeStatus::unknown_id);
  x = f;
  x.id = proto::id_of(proto::Kind::sensor_pos, 4).id;
  rejects(x, DecodeStatus::unknown_id);
  // an angle beyond pi (psi code 0x7FFFF = 4 rad)
  x = f;
  x.data[5] = static_cast<std::uint8_t>(x.data[5] | 0xF0u);
  x.data[6] = 0xFF;
  x.data[7] = static_cast<std::uint8_t>((x.data[7] & 0xF0u) | 0x07u);
  rejects(x, DecodeStatus::out_of_range);

  // controls: reserved bits, throttle above 1, the most negative surface code
  const air::Controls gc{4, 1, {}, fx::host::to_q<30>(0.5)};
  const hal::CanFrame cf = air::encode(gc).frame;
  air::Controls out{};
  out.vehicle = 9;
  hal::CanFrame y = cf;
  y.data[7] = static_cast<std::uint8_t>(y.data[7] | 0x08u);  // bit 59: reserved
  CHECK(air::decode(y, out) == DecodeStatus::out_of_range);
  y = cf;
  y.data[7] = static_cast<std::uint8_t>(y.data[7] | 0x03u);  // throttle code bits 11..12 set: > 4096
  y.data[6] = 0xFF;
  CHECK(air::decode(y, out) == DecodeStatus::out_of_range);
  y = cf;
  y.data[0] = 0;
  y.data[1] = 0x40;  // de code -2^14
  CHECK(air::decode(y, out) == DecodeStatus::out_of_range);
  LONGS_EQUAL(9, out.vehicle);
}
