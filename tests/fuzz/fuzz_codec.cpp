// libFuzzer target: every frame decoder of firmware/protocol on arbitrary frames.
// Invariants (besides no crash and no undefined behaviour under ASan + UBSan):
//  - decode() fails exactly when check_frame() fails for the kind, or with out_of_range
//    (a field code outside its range, a reserved bit); never with another status;
//  - a frame that decodes is the encoding of what it decoded to: encode(decode(f)) == f
//    (identifier, length and the payload bytes), so no two frames decode alike and
//    nothing of a decoded frame is ignored;
//  - decode_state_dev (the node's hot path) agrees with decode(StateDev) field by field;
//  - parse_id and the kind table agree with the decoders' identifier checks.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>

#include "fuzz_common.hpp"
#include "protocol/protocol.hpp"

namespace {

bool same_wire(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote) return false;
  return std::memcmp(a.data.data(), b.data.data(), a.len <= 8 ? a.len : 8) == 0;
}

template <class Msg, class Decode, class Encode>
void check_kind(const hal::CanFrame& f, proto::Kind k, Decode decode, Encode encode) {
  Msg m{};
  const proto::DecodeStatus s = decode(f, m);
  const proto::DecodeStatus pre = proto::check_frame(f, k);
  if (pre != proto::DecodeStatus::ok) {
    FUZZ_CHECK(s == pre);
    return;
  }
  FUZZ_CHECK(s == proto::DecodeStatus::ok || s == proto::DecodeStatus::out_of_range);
  if (s != proto::DecodeStatus::ok) return;
  const proto::EncodeResult e = encode(m);
  FUZZ_CHECK(e.ok());
  FUZZ_CHECK(same_wire(e.frame, f));
  Msg again{};
  FUZZ_CHECK(decode(e.frame, again) == proto::DecodeStatus::ok);
  const proto::EncodeResult e2 = encode(again);
  FUZZ_CHECK(e2.ok() && same_wire(e2.frame, f));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes b(data, size);
  // The STATE_DEV resolution: two bytes, fraction bits modulo 17 (every legal scale).
  const int pos_frac = b.u8() % 17, vel_frac = b.u8() % 17;
  const std::optional<proto::DevScale> scale = proto::DevScale::make(pos_frac, vel_frac);
  FUZZ_CHECK(scale.has_value());
  const proto::DevScale sc = *scale;
  while (!b.empty()) {
    const hal::CanFrame f = fuzz::frame(b);

    const proto::ParsedId p = proto::parse_id(f.id, f.extended);
    if (p.ok()) {
      FUZZ_CHECK(p.kind >= proto::Kind::sync && p.kind <= proto::Kind::status);
      FUZZ_CHECK(proto::id_of(p.kind, p.node).ok && proto::id_of(p.kind, p.node).id == f.id);
    }

    using namespace proto;
    check_kind<Sync>(f, Kind::sync, [](const hal::CanFrame& x, Sync& m) { return decode(x, m); },
                     [](const Sync& m) { return encode(m); });
    check_kind<StateDev>(f, Kind::state_dev, [sc](const hal::CanFrame& x, StateDev& m) { return decode(x, m, sc); },
                         [sc](const StateDev& m) { return encode(m, sc); });
    check_kind<StateAbsPos>(f, Kind::state_abs_pos, [](const hal::CanFrame& x, StateAbsPos& m) { return decode(x, m); },
                            [](const StateAbsPos& m) { return encode(m); });
    check_kind<StateAbsVel>(f, Kind::state_abs_vel, [](const hal::CanFrame& x, StateAbsVel& m) { return decode(x, m); },
                            [](const StateAbsVel& m) { return encode(m); });
    check_kind<SensorPos>(f, Kind::sensor_pos, [](const hal::CanFrame& x, SensorPos& m) { return decode(x, m); },
                          [](const SensorPos& m) { return encode(m); });
    check_kind<SensorVel>(f, Kind::sensor_vel, [](const hal::CanFrame& x, SensorVel& m) { return decode(x, m); },
                          [](const SensorVel& m) { return encode(m); });
    check_kind<Actuator>(f, Kind::actuator, [](const hal::CanFrame& x, Actuator& m) { return decode(x, m); },
                         [](const Actuator& m) { return encode(m); });
    check_kind<RefCheck>(f, Kind::ref_check, [](const hal::CanFrame& x, RefCheck& m) { return decode(x, m); },
                         [](const RefCheck& m) { return encode(m); });
    check_kind<Status>(f, Kind::status, [](const hal::CanFrame& x, Status& m) { return decode(x, m); },
                       [](const Status& m) { return encode(m); });

    // The node's by-value decoder agrees with the message decoder.
    StateDev m{};
    const DecodeStatus s = decode(f, m, sc);
    const StateDevResult r = decode_state_dev(f, sc);
    FUZZ_CHECK(r.status == s);
    if (s == DecodeStatus::ok) {
      FUZZ_CHECK(r.msg.vehicle == m.vehicle && r.msg.seq == m.seq && r.msg.dx == m.dx && r.msg.dy == m.dy &&
                 r.msg.dvx == m.dvx && r.msg.dvy == m.dvy && r.msg.has_velocity == m.has_velocity &&
                 r.msg.at_limit == m.at_limit);
      FUZZ_CHECK(reject_reason(s) == Reject::unknown_id);  // ok maps to unknown_id (never counted)
    }
  }
  return 0;
}
