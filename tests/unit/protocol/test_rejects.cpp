// Every rejection reason of every decoder, and the no-partial-write guarantee: a failed
// decode leaves the output object byte-for-byte unchanged.
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <cstring>
#include <random>

#include "protocol/bits.hpp"
#include "protocol/messages.hpp"
#include "seed.hpp"

using proto::DecodeStatus;
using proto::DevScale;
using proto::Kind;

namespace {

/// Decode f into an object pre-filled with a byte pattern; check that on failure not a
/// single byte changed. Returns the status.
template <class Msg, class... Extra>
DecodeStatus decode_checked(const hal::CanFrame& f, Extra... extra) {
  Msg out;
  std::memset(static_cast<void*>(&out), 0xA5, sizeof out);
  unsigned char before[sizeof(Msg)];
  std::memcpy(before, static_cast<const void*>(&out), sizeof out);
  const DecodeStatus s = proto::decode(f, out, extra...);
  if (s != DecodeStatus::ok) CHECK_EQUAL(0, std::memcmp(before, static_cast<const void*>(&out), sizeof out));
  return s;
}

/// A well-formed frame of kind k from node n with payload word w.
hal::CanFrame frame(Kind k, std::uint8_t n, std::uint64_t w) {
  hal::CanFrame f;
  f.id = proto::id_of(k, n).id;
  f.len = proto::frame_length(k);
  proto::bits::store_le(w, f.data, f.len);
  return f;
}

DecodeStatus decode_any(Kind k, const hal::CanFrame& f) {
  switch (k) {
    case Kind::sync: return decode_checked<proto::Sync>(f);
    case Kind::state_dev: return decode_checked<proto::StateDev>(f, DevScale::nondimensional());
    case Kind::state_abs_pos: return decode_checked<proto::StateAbsPos>(f);
    case Kind::state_abs_vel: return decode_checked<proto::StateAbsVel>(f);
    case Kind::sensor_pos: return decode_checked<proto::SensorPos>(f);
    case Kind::sensor_vel: return decode_checked<proto::SensorVel>(f);
    case Kind::actuator: return decode_checked<proto::Actuator>(f);
    case Kind::ref_check: return decode_checked<proto::RefCheck>(f);
    case Kind::status: return decode_checked<proto::Status>(f);
  }
  return DecodeStatus::ok;
}

constexpr Kind kKinds[] = {Kind::sync,       Kind::state_dev,  Kind::state_abs_pos, Kind::state_abs_vel, Kind::sensor_pos,
                           Kind::sensor_vel, Kind::actuator,   Kind::ref_check,     Kind::status};

std::uint8_t legal_node(Kind k) { return k == Kind::sync ? 0 : 5; }

}  // namespace

TEST_GROUP(ProtocolRejects){};

TEST(ProtocolRejects, WellFormedZeroPayloadsDecode) {
  for (Kind k : kKinds) CHECK(decode_any(k, frame(k, legal_node(k), 0)) == DecodeStatus::ok);
}

TEST(ProtocolRejects, WrongLengthForEveryKindAndEveryOtherLength) {
  for (Kind k : kKinds) {
    for (std::uint8_t len = 0; len <= 8; ++len) {
      hal::CanFrame f = frame(k, legal_node(k), 0);
      f.len = len;
      const DecodeStatus want = len == proto::frame_length(k) ? DecodeStatus::ok : DecodeStatus::wrong_length;
      CHECK(decode_any(k, f) == want);
    }
  }
}

TEST(ProtocolRejects, ExtendedAndRemoteFramesAreNotClassical) {
  for (Kind k : kKinds) {
    hal::CanFrame f = frame(k, legal_node(k), 0);
    f.extended = true;
    CHECK(decode_any(k, f) == DecodeStatus::not_classical);
    f.extended = false;
    f.remote = true;
    CHECK(decode_any(k, f) == DecodeStatus::not_classical);
    f.remote = false;
    f.id = 0x800u | f.id;
    CHECK(decode_any(k, f) == DecodeStatus::not_classical);
  }
}

TEST(ProtocolRejects, UnknownIdsAndIllegalNodes) {
  for (Kind k : kKinds) {
    hal::CanFrame f = frame(k, legal_node(k), 0);
    for (std::uint32_t fc : {0u, 10u, 31u}) {
      f.id = (fc << 6) | 5u;
      CHECK(decode_any(k, f) == DecodeStatus::unknown_id);
    }
  }
  hal::CanFrame f = frame(Kind::sync, 0, 0);
  f.id = 0x045;  // SYNC from node 5
  CHECK(decode_any(Kind::sync, f) == DecodeStatus::unknown_id);
  f = frame(Kind::state_dev, 1, 0);
  f.id = 0x080;  // state frame from node 0
  CHECK(decode_any(Kind::state_dev, f) == DecodeStatus::unknown_id);
  f = frame(Kind::ref_check, 0, 0);
  CHECK(decode_any(Kind::ref_check, f) == DecodeStatus::ok);  // node 0 may send it
}

TEST(ProtocolRejects, WrongKindForEveryPairOfKinds) {
  for (Kind sent : kKinds) {
    for (Kind dec : kKinds) {
      if (sent == dec) continue;
      const hal::CanFrame f = frame(sent, legal_node(sent), 0);
      CHECK(decode_any(dec, f) == DecodeStatus::wrong_kind);
    }
  }
}

TEST(ProtocolRejects, OutOfRangeCodes) {
  using proto::bits::put;
  using proto::bits::put_s;
  // StateDev: the N/A code in a position field; N/A in one velocity field only.
  for (unsigned start : {0u, 15u}) {
    std::uint64_t w = 0;
    put_s(w, start, 15, -16384);
    CHECK(decode_any(Kind::state_dev, frame(Kind::state_dev, 3, w)) == DecodeStatus::out_of_range);
  }
  for (unsigned start : {30u, 45u}) {
    std::uint64_t w = 0;
    put_s(w, start, 15, -16384);
    CHECK(decode_any(Kind::state_dev, frame(Kind::state_dev, 3, w)) == DecodeStatus::out_of_range);
  }
  {
    std::uint64_t w = 0;
    put_s(w, 30, 15, -16384);
    put_s(w, 45, 15, -16384);
    proto::StateDev d;
    CHECK(proto::decode(frame(Kind::state_dev, 3, w), d, DevScale::nondimensional()) == DecodeStatus::ok);
    CHECK_FALSE(d.has_velocity);
  }
  // Velocity frames: N/A in one field only.
  for (Kind k : {Kind::state_abs_vel, Kind::sensor_vel}) {
    for (unsigned start : {0u, 30u}) {
      std::uint64_t w = 0;
      put_s(w, start, 30, -(1 << 29));
      CHECK(decode_any(k, frame(k, 9, w)) == DecodeStatus::out_of_range);
    }
  }
  // Actuator: code -2^27 (below the clamp range), undefined modes, each reserved bit.
  for (unsigned start : {0u, 28u}) {
    std::uint64_t w = 0;
    put_s(w, start, 28, -(1 << 27));
    CHECK(decode_any(Kind::actuator, frame(Kind::actuator, 9, w)) == DecodeStatus::out_of_range);
  }
  for (unsigned b = 62; b < 64; ++b) {
    CHECK(decode_any(Kind::actuator, frame(Kind::actuator, 9, std::uint64_t{1} << b)) == DecodeStatus::out_of_range);
  }
  for (std::uint64_t mode = proto::actuator_mode_count; mode < 4; ++mode) {
    std::uint64_t w = 0;
    put(w, 60, 2, mode);
    CHECK(decode_any(Kind::actuator, frame(Kind::actuator, 9, w)) == DecodeStatus::out_of_range);
  }
  // RefCheck: reserved bits 44..47.
  for (unsigned b = 44; b < 48; ++b) {
    CHECK(decode_any(Kind::ref_check, frame(Kind::ref_check, 0, std::uint64_t{1} << b)) == DecodeStatus::out_of_range);
  }
  // Status: undefined modes and laws, reserved bits 62..63.
  for (std::uint64_t mode = proto::mode_count; mode < 8; ++mode) {
    std::uint64_t w = 0;
    put(w, 4, 3, mode);
    CHECK(decode_any(Kind::status, frame(Kind::status, 2, w)) == DecodeStatus::out_of_range);
  }
  for (std::uint64_t law = proto::law_count; law < 8; ++law) {
    std::uint64_t w = 0;
    put(w, 7, 3, law);
    CHECK(decode_any(Kind::status, frame(Kind::status, 2, w)) == DecodeStatus::out_of_range);
  }
  for (unsigned b = 62; b < 64; ++b) {
    CHECK(decode_any(Kind::status, frame(Kind::status, 2, std::uint64_t{1} << b)) == DecodeStatus::out_of_range);
  }
}

TEST(ProtocolRejects, BytesBeyondTheLengthAreIgnored) {
  hal::CanFrame f = frame(Kind::sync, 0, 0x12345678u);
  f.data[4] = 0xFF;
  f.data[7] = 0xEE;
  proto::Sync s;
  CHECK(proto::decode(f, s) == DecodeStatus::ok);
  CHECK_EQUAL(0x12345678u, s.tick);
}

TEST(ProtocolRejects, EncodeRefusesIllegalNodesAndEnumerators) {
  for (std::uint8_t n : {std::uint8_t{0}, std::uint8_t{64}, std::uint8_t{255}}) {
    proto::StateDev m;
    m.vehicle = n;
    const auto e = proto::encode(m, DevScale::nondimensional());
    CHECK(e.status == proto::EncodeStatus::bad_node);
    CHECK(e.frame == hal::CanFrame{});
    proto::SensorPos p;
    p.vehicle = n;
    CHECK(proto::encode(p).status == proto::EncodeStatus::bad_node);
    proto::Actuator a;
    a.vehicle = n;
    CHECK(proto::encode(a).status == proto::EncodeStatus::bad_node);
    proto::Status st;
    st.vehicle = n;
    CHECK(proto::encode(st).status == proto::EncodeStatus::bad_node);
  }
  proto::Actuator act;
  act.vehicle = 3;
  act.mode = static_cast<proto::ActuatorMode>(2);
  CHECK(proto::encode(act).status == proto::EncodeStatus::bad_value);
  proto::RefCheck r;
  r.node = 64;
  CHECK(proto::encode(r).status == proto::EncodeStatus::bad_node);
  proto::Status st;
  st.vehicle = 4;
  st.mode = static_cast<proto::Mode>(proto::mode_count);
  CHECK(proto::encode(st).status == proto::EncodeStatus::bad_value);
  st.mode = proto::Mode::normal;
  st.law = static_cast<proto::Law>(7);
  CHECK(proto::encode(st).status == proto::EncodeStatus::bad_value);
  st.law = proto::Law::luenberger;
  st.can_state = static_cast<proto::CanState>(4);
  const auto e = proto::encode(st);
  CHECK(e.status == proto::EncodeStatus::bad_value);
  CHECK(e.frame == hal::CanFrame{});
}

TEST(ProtocolRejects, RandomFramesEitherFailCleanlyOrReencodeIdentically) {
  // Fuzz: random ids, lengths and payloads. Every decoder returns a defined status; on
  // ok, encoding the decoded message reproduces the frame exactly (the wire format is
  // canonical: each accepted frame has exactly one meaning).
  auto g = prototest::rng(11);
  const DevScale sc = DevScale::nondimensional();
  for (int i = 0; i < 200000; ++i) {
    hal::CanFrame f;
    const Kind k = kKinds[g() % 9];
    const bool valid_id = (g() % 4) != 0;
    f.id = valid_id ? proto::id_of(k, k == Kind::sync ? 0 : static_cast<std::uint8_t>(1 + g() % 63)).id
                    : static_cast<std::uint32_t>(g() % 0x900);
    f.len = (g() % 4) != 0 ? proto::frame_length(k) : static_cast<std::uint8_t>(g() % 9);
    proto::bits::store_le(g(), f.data, 8);
    hal::CanFrame canon = f;  // the bytes beyond len do not count
    proto::bits::store_le(proto::bits::load_le(f.data, f.len), canon.data, f.len);
    auto same = [&](const proto::EncodeResult& e) {
      CHECK(e.ok());
      CHECK_EQUAL(0u, e.clamped);
      CHECK(e.frame == canon);
    };
    switch (k) {
      case Kind::sync: {
        proto::Sync m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::state_dev: {
        proto::StateDev m;
        if (proto::decode(f, m, sc) == DecodeStatus::ok) same(proto::encode(m, sc));
        break;
      }
      case Kind::state_abs_pos: {
        proto::StateAbsPos m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::state_abs_vel: {
        proto::StateAbsVel m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::sensor_pos: {
        proto::SensorPos m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::sensor_vel: {
        proto::SensorVel m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::actuator: {
        proto::Actuator m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::ref_check: {
        proto::RefCheck m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
      case Kind::status: {
        proto::Status m;
        if (proto::decode(f, m) == DecodeStatus::ok) same(proto::encode(m));
        break;
      }
    }
  }
}

TEST(ProtocolRejects, DecodeFailuresMapToStatusCounters) {
  CHECK(proto::reject_reason(DecodeStatus::wrong_length) == proto::Reject::wrong_length);
  CHECK(proto::reject_reason(DecodeStatus::out_of_range) == proto::Reject::out_of_range);
  CHECK(proto::reject_reason(DecodeStatus::unknown_id) == proto::Reject::unknown_id);
  CHECK(proto::reject_reason(DecodeStatus::not_classical) == proto::Reject::unknown_id);
  CHECK(proto::reject_reason(DecodeStatus::wrong_kind) == proto::Reject::unknown_id);
}
