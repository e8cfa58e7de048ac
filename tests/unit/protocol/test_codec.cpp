// Encode/decode round trips over the whole signal ranges. The oracle is an
// independent double-precision model of each signal: code = clamp(floor(v * 2^f + 1/2),
// -limit, limit), value = code * 2^-f. Seeds are printed (seed.hpp).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "fixed/host_convert.hpp"
#include "protocol/bits.hpp"
#include "protocol/messages.hpp"
#include "seed.hpp"

using proto::DecodeStatus;
using proto::DevScale;

namespace {

struct Oracle {
  std::int64_t code;  ///< after clamping
  bool clamped;
};

/// The wire code of a Q16 value for a field with `frac` fraction bits and limit.
Oracle oracle(std::int32_t raw16, int frac, std::int64_t limit) {
  const double v = std::ldexp(static_cast<double>(raw16), -16);
  const double c = std::floor(std::ldexp(v, frac) + 0.5);
  if (c > static_cast<double>(limit)) return {limit, true};
  if (c < -static_cast<double>(limit)) return {-limit, true};
  return {static_cast<std::int64_t>(c), false};
}

std::int32_t decoded_raw(std::int64_t code, int frac) { return static_cast<std::int32_t>(std::ldexp(static_cast<double>(code), 16 - frac)); }

/// A raw Q16 value: half of the draws uniform over the signal's range (plus a margin),
/// half uniform over the whole int32 range (mostly clamped).
std::int32_t draw(std::mt19937_64& g, int frac, std::int64_t limit) {
  if (g() & 1u) return static_cast<std::int32_t>(static_cast<std::uint32_t>(g()));
  const double span = std::ldexp(static_cast<double>(limit) + 2.0, 16 - frac);
  std::uniform_real_distribution<double> u(-span, span);
  return static_cast<std::int32_t>(u(g));
}

std::uint64_t payload(const hal::CanFrame& f) { return proto::bits::load_le(f.data, f.len); }

void check_unused_bytes_zero(const hal::CanFrame& f) {
  for (unsigned j = f.len; j < 8; ++j) CHECK_EQUAL(0u, f.data[j]);
  CHECK_FALSE(f.extended);
  CHECK_FALSE(f.remote);
}

constexpr int kSamples = 20000;

void state_dev_round_trip(DevScale sc, std::uint64_t salt) {
  auto g = prototest::rng(salt);
  for (int i = 0; i < kSamples; ++i) {
    proto::StateDev m;
    m.vehicle = static_cast<std::uint8_t>(1 + g() % 63);
    m.seq = static_cast<std::uint8_t>(g());
    m.dx = fx::Dist::from_raw(draw(g, sc.pos_frac(), proto::dev_limit));
    m.dy = fx::Dist::from_raw(draw(g, sc.pos_frac(), proto::dev_limit));
    m.dvx = fx::Vel::from_raw(draw(g, sc.vel_frac(), proto::dev_limit));
    m.dvy = fx::Vel::from_raw(draw(g, sc.vel_frac(), proto::dev_limit));
    m.has_velocity = (g() % 8) != 0;
    const proto::EncodeResult e = proto::encode(m, sc);
    CHECK(e.ok());
    CHECK_EQUAL(proto::id_of(proto::Kind::state_dev, m.vehicle).id, e.frame.id);
    CHECK_EQUAL(8u, e.frame.len);
    check_unused_bytes_zero(e.frame);

    const Oracle ox = oracle(m.dx.raw, sc.pos_frac(), proto::dev_limit);
    const Oracle oy = oracle(m.dy.raw, sc.pos_frac(), proto::dev_limit);
    const Oracle ovx = oracle(m.dvx.raw, sc.vel_frac(), proto::dev_limit);
    const Oracle ovy = oracle(m.dvy.raw, sc.vel_frac(), proto::dev_limit);
    const unsigned want_clamped = (ox.clamped ? 1u : 0u) | (oy.clamped ? 2u : 0u) |
                                  (m.has_velocity && ovx.clamped ? 4u : 0u) | (m.has_velocity && ovy.clamped ? 8u : 0u);
    CHECK_EQUAL(want_clamped, e.clamped);
    // The wire bits themselves (independent of the decoder).
    const std::uint64_t w = payload(e.frame);
    CHECK_EQUAL(ox.code, proto::bits::get_s(w, 0, 15));
    CHECK_EQUAL(oy.code, proto::bits::get_s(w, 15, 15));
    CHECK_EQUAL(m.has_velocity ? ovx.code : -16384, proto::bits::get_s(w, 30, 15));
    CHECK_EQUAL(m.has_velocity ? ovy.code : -16384, proto::bits::get_s(w, 45, 15));
    CHECK_EQUAL(m.seq % 16u, proto::bits::get_u(w, 60, 4));

    proto::StateDev d;
    CHECK(proto::decode(e.frame, d, sc) == DecodeStatus::ok);
    CHECK_EQUAL(m.vehicle, d.vehicle);
    CHECK_EQUAL(m.seq % 16u, d.seq);
    CHECK_EQUAL(decoded_raw(ox.code, sc.pos_frac()), d.dx.raw);
    CHECK_EQUAL(decoded_raw(oy.code, sc.pos_frac()), d.dy.raw);
    CHECK_EQUAL(m.has_velocity, d.has_velocity);
    CHECK_EQUAL(m.has_velocity ? decoded_raw(ovx.code, sc.vel_frac()) : 0, d.dvx.raw);
    CHECK_EQUAL(m.has_velocity ? decoded_raw(ovy.code, sc.vel_frac()) : 0, d.dvy.raw);
    // Unclamped values come back within half an LSB.
    if (!ox.clamped) CHECK(std::abs(static_cast<double>(d.dx.raw) - m.dx.raw) <= std::ldexp(0.5, 16 - sc.pos_frac()));
    if (!ovx.clamped && m.has_velocity) {
      CHECK(std::abs(static_cast<double>(d.dvx.raw) - m.dvx.raw) <= std::ldexp(0.5, 16 - sc.vel_frac()));
    }
    // Clamped on the sender => at the limit on the receiver.
    CHECK_EQUAL(want_clamped, want_clamped & d.at_limit);
  }
}

}  // namespace

TEST_GROUP(ProtocolCodec){};

TEST(ProtocolCodec, StateDevRoundTripNondimensional) { state_dev_round_trip(DevScale::nondimensional(), 1); }
TEST(ProtocolCodec, StateDevRoundTripMetre) { state_dev_round_trip(DevScale::metre(), 2); }
TEST(ProtocolCodec, StateDevRoundTripEveryScale) {
  for (int p = 0; p <= DevScale::max_frac; ++p) {
    const auto sc = DevScale::make(p, DevScale::max_frac - p);
    CHECK(sc.has_value());
    state_dev_round_trip(*sc, 100u + static_cast<unsigned>(p));
  }
  CHECK_FALSE(DevScale::make(17, 0).has_value());
  CHECK_FALSE(DevScale::make(0, -1).has_value());
}

TEST(ProtocolCodec, StateDevEveryCodeIsExact) {
  // Exhaustive over all 2^15 - 1 legal codes of one field (the others are shifts of
  // the same path): value = code * LSB encodes to code and decodes to the value.
  const DevScale sc = DevScale::nondimensional();
  for (std::int32_t c = -proto::dev_limit; c <= proto::dev_limit; ++c) {
    proto::StateDev m;
    m.vehicle = 32;
    m.dx = fx::Dist::from_raw(c * 4);
    m.dvy = fx::Vel::from_raw(c * 8);
    const auto e = proto::encode(m, sc);
    CHECK_EQUAL(0u, e.clamped);
    proto::StateDev d;
    CHECK(proto::decode(e.frame, d, sc) == DecodeStatus::ok);
    CHECK_EQUAL(m.dx.raw, d.dx.raw);
    CHECK_EQUAL(m.dvy.raw, d.dvy.raw);
    CHECK_EQUAL((c == proto::dev_limit || c == -proto::dev_limit) ? 9u : 0u, d.at_limit);
  }
}

TEST(ProtocolCodec, NondimensionalScaleMeetsThePapersNeeds) {
  // 0.5 DU initial errors fit with margin; resolution <= 1e-4 DU (docs/protocol.md).
  const DevScale sc = DevScale::nondimensional();
  const double lsb = std::ldexp(1.0, -sc.pos_frac());
  CHECK(lsb <= 1e-4);
  CHECK(proto::dev_limit * lsb >= 0.99);
  proto::StateDev m;
  m.vehicle = 1;
  m.dx = fx::host::to_q<16>(0.5);
  m.dy = fx::host::to_q<16>(-0.5);
  m.dvx = fx::host::to_q<16>(1.5);
  m.dvy = fx::host::to_q<16>(-1.5);
  CHECK_EQUAL(0u, proto::encode(m, sc).clamped);
  m.dx = fx::host::to_q<16>(1.01);
  CHECK_EQUAL(1u, proto::encode(m, sc).clamped);
}

namespace {
template <class Msg>
void vel_round_trip(std::uint64_t salt) {
  auto g = prototest::rng(salt);
  for (int i = 0; i < kSamples; ++i) {
    Msg m;
    m.vehicle = static_cast<std::uint8_t>(1 + g() % 63);
    m.seq = static_cast<std::uint8_t>(g());
    m.vx = fx::Vel::from_raw(draw(g, 16, proto::vel_limit));
    m.vy = fx::Vel::from_raw(draw(g, 16, proto::vel_limit));
    m.valid = (g() % 8) != 0;
    const auto e = proto::encode(m);
    CHECK(e.ok());
    check_unused_bytes_zero(e.frame);
    const Oracle ox = oracle(m.vx.raw, 16, proto::vel_limit);
    const Oracle oy = oracle(m.vy.raw, 16, proto::vel_limit);
    CHECK_EQUAL(m.valid ? ((ox.clamped ? 1u : 0u) | (oy.clamped ? 2u : 0u)) : 0u, e.clamped);
    Msg d;
    CHECK(proto::decode(e.frame, d) == DecodeStatus::ok);
    CHECK_EQUAL(m.vehicle, d.vehicle);
    CHECK_EQUAL(m.seq % 16u, d.seq);
    CHECK_EQUAL(m.valid, d.valid);
    CHECK_EQUAL(m.valid ? ox.code : 0, d.vx.raw);
    CHECK_EQUAL(m.valid ? oy.code : 0, d.vy.raw);
  }
}

template <class Msg>
void pos_round_trip(std::uint64_t salt) {
  auto g = prototest::rng(salt);
  for (int i = 0; i < kSamples; ++i) {
    Msg m;
    m.vehicle = static_cast<std::uint8_t>(1 + g() % 63);
    m.seq = static_cast<std::uint8_t>(g());
    m.x = static_cast<std::uint32_t>(g());  // bits above 29 must be ignored
    m.y = static_cast<std::uint32_t>(g());
    const auto e = proto::encode(m);
    CHECK(e.ok());
    CHECK_EQUAL(0u, e.clamped);
    Msg d;
    CHECK(proto::decode(e.frame, d) == DecodeStatus::ok);
    CHECK_EQUAL(m.x & proto::wrap_mask, d.x);
    CHECK_EQUAL(m.y & proto::wrap_mask, d.y);
    CHECK_EQUAL(m.seq % 16u, d.seq);
    CHECK_EQUAL(m.vehicle, d.vehicle);
  }
}
}  // namespace

TEST(ProtocolCodec, AbsVelAndSensorVelRoundTrip) {
  vel_round_trip<proto::StateAbsVel>(3);
  vel_round_trip<proto::SensorVel>(4);
}

TEST(ProtocolCodec, AbsPosAndSensorPosRoundTrip) {
  pos_round_trip<proto::StateAbsPos>(5);
  pos_round_trip<proto::SensorPos>(6);
}

TEST(ProtocolCodec, WrappedPositionsRecoverDifferencesAndAbsolutes) {
  // Oracle: positions in double; a true distance below 8192 units is recovered to
  // within the 2^-16 rounding of each operand, however far from the origin.
  auto g = prototest::rng(7);
  std::uniform_real_distribution<double> far(-1.0e9, 1.0e9);
  std::uniform_real_distribution<double> near(-8191.0, 8191.0);
  // Each operand is rounded twice: to Q31.32 by to_pos (2^-33) and to 2^-16 on the
  // wire (2^-17); a difference carries both operands' errors.
  const double one = std::ldexp(1.0, -17) + std::ldexp(1.0, -33);
  for (int i = 0; i < kSamples; ++i) {
    const double a = far(g);
    const double b = a + near(g);
    const fx::Pos pa = fx::host::to_pos(a);
    const fx::Pos pb = fx::host::to_pos(b);
    const std::uint32_t wa = proto::wrap_position(pa);
    const std::uint32_t wb = proto::wrap_position(pb);
    CHECK(wa <= proto::wrap_mask);
    const double d = fx::host::to_double(proto::wrapped_delta(wa, wb));
    CHECK(std::abs(d - (a - b)) <= 2.0 * one);
    const fx::Pos ua = proto::unwrap_position(wa, pb);
    CHECK(std::abs(fx::host::to_double(ua) - a) <= one);
    CHECK_EQUAL(wa, proto::wrap_position(ua));
  }
}

TEST(ProtocolCodec, ActuatorRoundTrip) {
  auto g = prototest::rng(8);
  for (int i = 0; i < kSamples; ++i) {
    proto::Actuator m;
    m.vehicle = static_cast<std::uint8_t>(1 + g() % 63);
    m.seq = static_cast<std::uint8_t>(g());
    m.mode = static_cast<proto::ActuatorMode>(g() % proto::actuator_mode_count);
    m.vdot = fx::Accel::from_raw(draw(g, 16, proto::act_limit));
    m.omega = fx::Rate::from_raw(draw(g, 16, proto::act_limit));
    const auto e = proto::encode(m);
    CHECK(e.ok());
    const Oracle ov = oracle(m.vdot.raw, 16, proto::act_limit);
    const Oracle ow = oracle(m.omega.raw, 16, proto::act_limit);
    CHECK_EQUAL((ov.clamped ? 1u : 0u) | (ow.clamped ? 2u : 0u), e.clamped);
    proto::Actuator d;
    CHECK(proto::decode(e.frame, d) == DecodeStatus::ok);
    CHECK_EQUAL(ov.code, d.vdot.raw);
    CHECK(m.mode == d.mode);
    CHECK_EQUAL(ow.code, d.omega.raw);
    CHECK_EQUAL(m.seq % 16u, d.seq);
    CHECK_EQUAL(0u, proto::bits::get_u(proto::bits::load_le(e.frame.data, 8), 62, 2));
  }
}

// The word-wise payload access of the codec (bits::load_frame / store_frame: two
// aligned 32-bit words, masked to the length) against the byte loops load_le /
// store_le, for every length 0..15 (a malformed frame may claim more than 8) and
// random payloads; and payload_words against the bytes in little-endian order.
TEST(ProtocolCodec, WordPayloadAccessEqualsByteLoops) {
  auto g = prototest::rng(21);
  for (int i = 0; i < kSamples; ++i) {
    hal::CanFrame f;
    const std::uint64_t w = g();
    for (unsigned j = 0; j < 8; ++j) f.data[j] = static_cast<std::uint8_t>(g());
    f.len = static_cast<std::uint8_t>(i % 16);
    CHECK(proto::bits::load_le(f.data, f.len) == proto::bits::load_frame(f));
    const auto words = proto::bits::payload_words(f);
    CHECK(words[0] == (static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8 |
                       static_cast<std::uint32_t>(f.data[2]) << 16 | static_cast<std::uint32_t>(f.data[3]) << 24));
    CHECK(words[1] == (static_cast<std::uint32_t>(f.data[4]) | static_cast<std::uint32_t>(f.data[5]) << 8 |
                       static_cast<std::uint32_t>(f.data[6]) << 16 | static_cast<std::uint32_t>(f.data[7]) << 24));
    hal::CanFrame a = f, b = f;
    proto::bits::store_le(w, a.data, a.len);
    proto::bits::store_frame(w, b);
    CHECK(a.data == b.data);
  }
  // constexpr: the constant-evaluation branch is the same layout.
  constexpr std::uint64_t k = [] {
    hal::CanFrame f;
    f.len = 6;
    proto::bits::store_frame(0x1122334455667788ull, f);
    return proto::bits::load_frame(f);
  }();
  CHECK(k == 0x334455667788ull);
}

TEST(ProtocolCodec, SyncRefCheckStatusRoundTrip) {
  auto g = prototest::rng(9);
  for (int i = 0; i < kSamples; ++i) {
    const proto::Sync s{static_cast<std::uint32_t>(g())};
    const auto es = proto::encode(s);
    CHECK(es.ok());
    CHECK_EQUAL(0x040u, es.frame.id);
    CHECK_EQUAL(4u, es.frame.len);
    check_unused_bytes_zero(es.frame);
    proto::Sync ds;
    CHECK(proto::decode(es.frame, ds) == DecodeStatus::ok);
    CHECK_EQUAL(s.tick, ds.tick);

    proto::RefCheck r;
    r.node = static_cast<std::uint8_t>(g() % 64);
    r.seq = static_cast<std::uint8_t>(g());
    r.check = static_cast<std::uint32_t>(g());
    r.version = static_cast<std::uint8_t>(g());
    const auto er = proto::encode(r);
    CHECK(er.ok());
    CHECK_EQUAL(6u, er.frame.len);
    check_unused_bytes_zero(er.frame);
    proto::RefCheck dr;
    CHECK(proto::decode(er.frame, dr) == DecodeStatus::ok);
    CHECK_EQUAL(r.node, dr.node);
    CHECK_EQUAL(r.check, dr.check);
    CHECK_EQUAL(r.version, dr.version);
    CHECK_EQUAL(r.seq % 16u, dr.seq);

    proto::Status st;
    st.vehicle = static_cast<std::uint8_t>(1 + g() % 63);
    st.seq = static_cast<std::uint8_t>(g());
    st.mode = static_cast<proto::Mode>(g() % proto::mode_count);
    st.law = static_cast<proto::Law>(g() % proto::law_count);
    st.faults = static_cast<std::uint8_t>(g());
    for (auto& c : st.rejects) c = static_cast<std::uint8_t>(g());
    st.can_state = static_cast<proto::CanState>(g() % 4);
    const auto et = proto::encode(st);
    CHECK(et.ok());
    proto::Status dt;
    CHECK(proto::decode(et.frame, dt) == DecodeStatus::ok);
    CHECK_EQUAL(st.vehicle, dt.vehicle);
    CHECK_EQUAL(st.seq % 16u, dt.seq);
    CHECK(st.mode == dt.mode);
    CHECK(st.law == dt.law);
    CHECK_EQUAL(st.faults, dt.faults);
    for (std::size_t k = 0; k < st.rejects.size(); ++k) CHECK_EQUAL(st.rejects[k] % 128u, dt.rejects[k]);
    CHECK(st.can_state == dt.can_state);
  }
}

TEST(ProtocolCodec, RejectCountersSaturateAndWrapOnTheWire) {
  proto::RejectCounters c;
  for (int i = 0; i < 130; ++i) c.bump(proto::Reject::spoof);
  c.bump(proto::Reject::stale);
  CHECK_EQUAL(130u, c.total(proto::Reject::spoof));
  const auto w = c.wire();
  CHECK_EQUAL(2u, w[static_cast<std::size_t>(proto::Reject::spoof)]);
  CHECK_EQUAL(1u, w[static_cast<std::size_t>(proto::Reject::stale)]);
  CHECK_EQUAL(0u, w[static_cast<std::size_t>(proto::Reject::wrong_length)]);
}
