// Identifier scheme: id_of / parse_id are inverse, collision-free, and priorities
// follow urgency (docs/protocol.md, "Identifiers").
#include <CppUTest/TestHarness.h>

#include <array>
#include <cstdint>

#include "protocol/ids.hpp"

using proto::IdStatus;
using proto::Kind;

static_assert(proto::id_of(Kind::sync, 0).id == 0x040);
static_assert(proto::id_of(Kind::state_dev, 1).id == 0x081);
static_assert(proto::id_of(Kind::status, 63).id == 0x27F);
static_assert(!proto::id_of(Kind::sync, 1).ok);
static_assert(proto::parse_id(0x0A0).kind == Kind::state_dev && proto::parse_id(0x0A0).node == 32);

namespace {
constexpr std::array<Kind, 9> kAllKinds{Kind::sync,       Kind::state_dev,  Kind::state_abs_pos,
                                        Kind::state_abs_vel, Kind::sensor_pos, Kind::sensor_vel,
                                        Kind::actuator,   Kind::ref_check,  Kind::status};
}  // namespace

TEST_GROUP(ProtocolIds){};

TEST(ProtocolIds, IdOfAndParseIdAreInverseForEveryKindAndNode) {
  for (Kind k : kAllKinds) {
    for (unsigned n = 0; n < 256; ++n) {
      const auto node = static_cast<std::uint8_t>(n);
      const proto::IdResult r = proto::id_of(k, node);
      CHECK_EQUAL(proto::node_valid(k, node), r.ok);
      if (!r.ok) {
        CHECK_EQUAL(0u, r.id);
        continue;
      }
      CHECK(r.id <= 0x7FFu);
      const proto::ParsedId p = proto::parse_id(r.id);
      CHECK(p.ok());
      CHECK(p.kind == k);
      CHECK_EQUAL(node, p.node);
    }
  }
}

TEST(ProtocolIds, EveryElevenBitIdParsesToItselfOrFails) {
  // Exhaustive over the whole 11-bit space: each valid id maps back to exactly itself
  // (so no two (kind, node) pairs share an id), and the number of valid ids is the
  // number of legal (kind, node) pairs.
  unsigned valid = 0;
  for (std::uint32_t id = 0; id <= 0x7FFu; ++id) {
    const proto::ParsedId p = proto::parse_id(id);
    if (!p.ok()) {
      CHECK(p.status == IdStatus::unknown_kind || p.status == IdStatus::bad_node);
      continue;
    }
    ++valid;
    CHECK_EQUAL(id, proto::id_of(p.kind, p.node).id);
  }
  // sync: node 0; ref_check: nodes 0..63; seven per-vehicle kinds: nodes 1..63.
  CHECK_EQUAL(1u + 64u + 7u * 63u, valid);
  CHECK(!proto::parse_id(0x000).ok());
}

TEST(ProtocolIds, ExtendedAndOversizedIdsAreNotProtocolIds) {
  CHECK(proto::parse_id(0x081, true).status == IdStatus::not_classical);
  CHECK(proto::parse_id(0x800).status == IdStatus::not_classical);
  CHECK(proto::parse_id(0x1FFFFFFFu).status == IdStatus::not_classical);
}

TEST(ProtocolIds, PriorityFollowsUrgency) {
  // Lower id wins arbitration: every SYNC < every state frame < every sensor/actuator
  // frame < every reference check < every status frame, for all legal nodes.
  auto max_id = [](Kind k) {
    unsigned m = 0;
    for (unsigned n = 0; n < 64; ++n) {
      const auto r = proto::id_of(k, static_cast<std::uint8_t>(n));
      if (r.ok && r.id > m) m = r.id;
    }
    return m;
  };
  auto min_id = [](Kind k) {
    unsigned m = 0xFFFF;
    for (unsigned n = 0; n < 64; ++n) {
      const auto r = proto::id_of(k, static_cast<std::uint8_t>(n));
      if (r.ok && r.id < m) m = r.id;
    }
    return m;
  };
  const std::array<std::array<Kind, 3>, 5> tiers{{{Kind::sync, Kind::sync, Kind::sync},
                                                  {Kind::state_dev, Kind::state_abs_pos, Kind::state_abs_vel},
                                                  {Kind::sensor_pos, Kind::sensor_vel, Kind::actuator},
                                                  {Kind::ref_check, Kind::ref_check, Kind::ref_check},
                                                  {Kind::status, Kind::status, Kind::status}}};
  for (std::size_t t = 0; t + 1 < tiers.size(); ++t) {
    for (Kind hi : tiers[t]) {
      for (Kind lo : tiers[t + 1]) CHECK(max_id(hi) < min_id(lo));
    }
  }
}

TEST(ProtocolIds, SpoofIsAFrameOnlyTheReceiverMaySend) {
  const std::uint8_t self = 7;
  auto parsed = [](Kind k, std::uint8_t n) { return proto::parse_id(proto::id_of(k, n).id); };
  CHECK(proto::claims_sender(parsed(Kind::state_dev, self), self));
  CHECK(proto::claims_sender(parsed(Kind::status, self), self));
  CHECK(proto::claims_sender(parsed(Kind::actuator, self), self));
  CHECK(proto::claims_sender(parsed(Kind::ref_check, self), self));
  CHECK_FALSE(proto::claims_sender(parsed(Kind::sensor_pos, self), self));  // addressed to self
  CHECK_FALSE(proto::claims_sender(parsed(Kind::sensor_vel, self), self));
  CHECK_FALSE(proto::claims_sender(parsed(Kind::state_dev, 6), self));
  CHECK_FALSE(proto::claims_sender(parsed(Kind::sync, 0), self));
  CHECK_FALSE(proto::claims_sender(proto::parse_id(0x7FF), self));
}

TEST(ProtocolIds, LengthsFitClassicalCan) {
  for (Kind k : kAllKinds) CHECK(proto::frame_length(k) <= 8u);
  CHECK_EQUAL(4u, proto::frame_length(Kind::sync));
  CHECK_EQUAL(6u, proto::frame_length(Kind::ref_check));
  CHECK_EQUAL(8u, proto::frame_length(Kind::state_dev));
}
