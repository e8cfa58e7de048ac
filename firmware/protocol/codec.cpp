// Encoders and decoders of messages.hpp. The layouts are documented there and in
// docs/protocol.md; host_sim/tools/gen_dbc.py carries the same numbers for the DBC.
#include <bit>
#include <cstdint>
#include <array>

#include "protocol/bits.hpp"
#include "protocol/messages.hpp"
#include "protocol/state_dev.hpp"

namespace proto {
namespace {

using bits::get_s;
using bits::get_u;
using bits::put;
using bits::put_s;

constexpr std::uint64_t seq_of(std::uint8_t s) noexcept { return s & (seq_modulus - 1u); }

/// Round a Q16 raw value to a wire code with `frac` fraction bits and clamp it to
/// +-limit; sets `flag` in `clamped` when clamping happened. In 32 bits: for a shift
/// s = 16 - frac in [0, 16] the rounded value (v >> s) + bit s-1 fits int32, and is the
/// same number fx::shift_round64 forms in 64 bits.
constexpr FX_INLINE std::int32_t to_code(std::int32_t raw16, int frac, std::int32_t limit, std::uint8_t flag,
                               std::uint8_t& clamped) noexcept {
  const int sh = fx::Dist::frac_bits - frac;
  const std::int32_t c = sh <= 0 ? raw16 : (raw16 >> sh) + ((raw16 >> (sh - 1)) & 1);
  if (c > limit) {
    clamped = static_cast<std::uint8_t>(clamped | flag);
    return limit;
  }
  if (c < -limit) {
    clamped = static_cast<std::uint8_t>(clamped | flag);
    return -limit;
  }
  return c;
}

/// Inverse of to_code for |code| <= limit + 1 < 2^30 (no overflow for frac <= 16):
/// code * 2^(16 - frac), formed modulo 2^32 like the int32 result it is narrowed to.
constexpr FX_INLINE std::int32_t from_code(std::int64_t code, int frac) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(code) << (fx::Dist::frac_bits - frac));
}

constexpr bool at_limit(std::int64_t code, std::int32_t limit) noexcept { return code == limit || code == -limit; }

EncodeResult start(Kind k, std::uint8_t node) noexcept {
  EncodeResult r;
  const IdResult id = id_of(k, node);
  if (!id.ok) {
    r.status = EncodeStatus::bad_node;
    return r;
  }
  r.frame.id = id.id;
  r.frame.len = frame_length(k);
  return r;
}

EncodeResult finish(EncodeResult r, std::uint64_t w) noexcept {
  bits::store_frame(w, r.frame);  // = store_le(w, data, len), as two word stores
  return r;
}

/// Header checks shared by all decoders; on ok, `node` holds the id's node number and
/// `w` the payload word.
inline FX_INLINE DecodeStatus open(const hal::CanFrame& f, Kind k, std::uint8_t& node, std::uint64_t& w) noexcept {
  // The frame a decoder expects, tested directly (k is a constant here): a classical
  // data frame whose identifier is k's function code with a node legal for k, and k's
  // length; exactly the frames check_frame passes. Anything else gets check_frame's
  // exact reason.
  const std::uint32_t n = f.id - (static_cast<std::uint32_t>(k) << node_bits);
  if (!f.extended && !f.remote && n < (1u << node_bits) && node_valid(k, static_cast<std::uint8_t>(n)) &&
      f.len == frame_length(k)) [[likely]] {
    node = static_cast<std::uint8_t>(n);
    w = bits::load_frame(f);
    return DecodeStatus::ok;
  }
  const DecodeStatus s = check_frame(f, k);
  if (s != DecodeStatus::ok) return s;
  node = static_cast<std::uint8_t>(f.id & ((1u << node_bits) - 1u));
  w = bits::load_frame(f);  // = load_le(f.data, f.len), from two word loads
  return DecodeStatus::ok;
}

template <Kind K>
EncodeResult encode_pos(const WrappedPos<K>& m) noexcept {
  EncodeResult r = start(K, m.vehicle);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  put(w, 0, wrap_bits, m.x);
  put(w, 30, wrap_bits, m.y);
  put(w, 60, seq_bits, seq_of(m.seq));
  return finish(r, w);
}

template <Kind K>
DecodeStatus decode_pos(const hal::CanFrame& f, WrappedPos<K>& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, K, node, w);
  if (s != DecodeStatus::ok) return s;
  out.vehicle = node;
  out.x = static_cast<std::uint32_t>(get_u(w, 0, wrap_bits));
  out.y = static_cast<std::uint32_t>(get_u(w, 30, wrap_bits));
  out.seq = static_cast<std::uint8_t>(get_u(w, 60, seq_bits));
  return DecodeStatus::ok;
}

template <Kind K>
EncodeResult encode_vel(const AbsVel<K>& m) noexcept {
  EncodeResult r = start(K, m.vehicle);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  if (m.valid) {
    put_s(w, 0, vel_bits, to_code(m.vx.raw, 16, vel_limit, 1u, r.clamped));
    put_s(w, 30, vel_bits, to_code(m.vy.raw, 16, vel_limit, 2u, r.clamped));
  } else {
    put_s(w, 0, vel_bits, -vel_limit - 1);
    put_s(w, 30, vel_bits, -vel_limit - 1);
  }
  put(w, 60, seq_bits, seq_of(m.seq));
  return finish(r, w);
}

template <Kind K>
DecodeStatus decode_vel(const hal::CanFrame& f, AbsVel<K>& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, K, node, w);
  if (s != DecodeStatus::ok) return s;
  const std::int64_t cx = get_s(w, 0, vel_bits);
  const std::int64_t cy = get_s(w, 30, vel_bits);
  const bool nx = cx == -vel_limit - 1;
  const bool ny = cy == -vel_limit - 1;
  if (nx != ny) return DecodeStatus::out_of_range;  // "not available" is all or nothing
  out.vehicle = node;
  out.valid = !nx;
  out.vx = fx::Vel::from_raw(nx ? 0 : from_code(cx, 16));
  out.vy = fx::Vel::from_raw(ny ? 0 : from_code(cy, 16));
  out.at_limit = static_cast<std::uint8_t>((at_limit(cx, vel_limit) ? 1u : 0u) | (at_limit(cy, vel_limit) ? 2u : 0u));
  out.seq = static_cast<std::uint8_t>(get_u(w, 60, seq_bits));
  return DecodeStatus::ok;
}

}  // namespace

DecodeStatus check_frame(const hal::CanFrame& f, Kind k) noexcept {
  if (f.extended || f.remote) return DecodeStatus::not_classical;
  const ParsedId p = parse_id(f.id, f.extended);
  if (p.status == IdStatus::not_classical) return DecodeStatus::not_classical;
  if (!p.ok()) return DecodeStatus::unknown_id;
  if (p.kind != k) return DecodeStatus::wrong_kind;
  if (f.len != frame_length(k)) return DecodeStatus::wrong_length;
  return DecodeStatus::ok;
}

// ---------------------------------------------------------------- SYNC

EncodeResult encode(const Sync& m) noexcept {
  EncodeResult r = start(Kind::sync, sync_master_node);
  std::uint64_t w = 0;
  put(w, 0, 32, m.tick);
  return finish(r, w);
}

DecodeStatus decode(const hal::CanFrame& f, Sync& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, Kind::sync, node, w);
  if (s != DecodeStatus::ok) return s;
  out.tick = static_cast<std::uint32_t>(get_u(w, 0, 32));
  return DecodeStatus::ok;
}

// ---------------------------------------------------------------- STATE_DEV
//
// The hot path of every period: the layout lives in protocol/state_dev.hpp (inline,
// two 32-bit words); these are its checked, by-value entry points.

EncodeResult encode_state_dev(std::uint8_t vehicle, std::uint8_t seq, fx::Dist dx, fx::Dist dy, fx::Vel dvx, fx::Vel dvy,
                              bool has_velocity, DevScale sc) noexcept {
  EncodeResult r;
  if (vehicle < min_vehicle || vehicle > max_vehicle) {
    r.status = EncodeStatus::bad_node;
    return r;
  }
  r.clamped = wire::pack_state_dev(r.frame, vehicle, seq, dx, dy, dvx, dvy, has_velocity, sc);
  return r;
}

EncodeResult encode(const StateDev& m, DevScale sc) noexcept {
  return encode_state_dev(m.vehicle, m.seq, m.dx, m.dy, m.dvx, m.dvy, m.has_velocity, sc);
}

StateDevResult decode_state_dev(const hal::CanFrame& f, DevScale sc) noexcept {
  StateDevResult r;
  if (!wire::is_state_dev_frame(f)) {
    // anything else gets check_frame's exact reason
    const DecodeStatus s = check_frame(f, Kind::state_dev);
    r.status = s != DecodeStatus::ok ? s : DecodeStatus::unknown_id;
    return r;
  }
  StateDev m;
  r.status = wire::unpack_state_dev(f, sc, m);
  if (r.status == DecodeStatus::ok) r.msg = m;
  return r;
}

DecodeStatus decode(const hal::CanFrame& f, StateDev& out, DevScale sc) noexcept {
  const StateDevResult r = decode_state_dev(f, sc);
  if (r.status == DecodeStatus::ok) out = r.msg;
  return r.status;
}

// ---------------------------------------------------------------- positions, velocities

EncodeResult encode(const StateAbsPos& m) noexcept { return encode_pos(m); }
EncodeResult encode(const SensorPos& m) noexcept { return encode_pos(m); }
DecodeStatus decode(const hal::CanFrame& f, StateAbsPos& out) noexcept { return decode_pos(f, out); }
DecodeStatus decode(const hal::CanFrame& f, SensorPos& out) noexcept { return decode_pos(f, out); }
EncodeResult encode(const StateAbsVel& m) noexcept { return encode_vel(m); }
EncodeResult encode(const SensorVel& m) noexcept { return encode_vel(m); }
DecodeStatus decode(const hal::CanFrame& f, StateAbsVel& out) noexcept { return decode_vel(f, out); }
DecodeStatus decode(const hal::CanFrame& f, SensorVel& out) noexcept { return decode_vel(f, out); }

// ---------------------------------------------------------------- ACTUATOR

EncodeResult encode(const Actuator& m) noexcept {
  EncodeResult r = start(Kind::actuator, m.vehicle);
  if (!r.ok()) return r;
  const auto mode = static_cast<std::uint8_t>(m.mode);
  if (mode >= actuator_mode_count) return EncodeResult{hal::CanFrame{}, EncodeStatus::bad_value, 0};
  std::uint64_t w = 0;
  put_s(w, 0, act_bits, to_code(m.vdot.raw, 16, act_limit, 1u, r.clamped));
  // omega travels at its own resolution (fx::Rate, 2^-24): the code is the raw value.
  static_assert(fx::Rate::frac_bits == actuator_omega_frac, "ACTUATOR omega carries fx::Rate as it is");
  put_s(w, 28, act_bits, to_code(m.omega.raw, fx::Dist::frac_bits, act_limit, 2u, r.clamped));
  put(w, 56, seq_bits, seq_of(m.seq));
  put(w, 60, 2, mode);
  return finish(r, w);
}

DecodeStatus decode(const hal::CanFrame& f, Actuator& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, Kind::actuator, node, w);
  if (s != DecodeStatus::ok) return s;
  const std::int64_t cv = get_s(w, 0, act_bits);
  const std::int64_t cw = get_s(w, 28, act_bits);
  const auto mode = static_cast<std::uint8_t>(get_u(w, 60, 2));
  // -2^27 is outside the clamp range [-act_limit, act_limit]; reserved bits must be 0.
  if (cv < -act_limit || cw < -act_limit || mode >= actuator_mode_count || get_u(w, 62, 2) != 0u) {
    return DecodeStatus::out_of_range;
  }
  out.vehicle = node;
  out.mode = static_cast<ActuatorMode>(mode);
  out.vdot = fx::Accel::from_raw(from_code(cv, 16));
  out.omega = fx::Rate::from_raw(static_cast<std::int32_t>(cw));  // the code is the raw Q7.24 value
  out.at_limit = static_cast<std::uint8_t>((at_limit(cv, act_limit) ? 1u : 0u) | (at_limit(cw, act_limit) ? 2u : 0u));
  out.seq = static_cast<std::uint8_t>(get_u(w, 56, seq_bits));
  return DecodeStatus::ok;
}

// ---------------------------------------------------------------- REF_CHECK

EncodeResult encode(const RefCheck& m) noexcept {
  EncodeResult r = start(Kind::ref_check, m.node);
  if (!r.ok()) return r;
  std::uint64_t w = 0;
  put(w, 0, 32, m.check);
  put(w, 32, 8, m.version);
  put(w, 40, seq_bits, seq_of(m.seq));
  return finish(r, w);
}

DecodeStatus decode(const hal::CanFrame& f, RefCheck& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, Kind::ref_check, node, w);
  if (s != DecodeStatus::ok) return s;
  if (get_u(w, 44, 4) != 0u) return DecodeStatus::out_of_range;
  out.node = node;
  out.check = static_cast<std::uint32_t>(get_u(w, 0, 32));
  out.version = static_cast<std::uint8_t>(get_u(w, 32, 8));
  out.seq = static_cast<std::uint8_t>(get_u(w, 40, seq_bits));
  return DecodeStatus::ok;
}

// ---------------------------------------------------------------- STATUS

EncodeResult encode(const Status& m) noexcept {
  EncodeResult r = start(Kind::status, m.vehicle);
  if (!r.ok()) return r;
  const auto mode = static_cast<std::uint8_t>(m.mode);
  const auto law = static_cast<std::uint8_t>(m.law);
  const auto cs = static_cast<std::uint8_t>(m.can_state);
  if (mode >= mode_count || law >= law_count || cs > 3u) {
    return EncodeResult{hal::CanFrame{}, EncodeStatus::bad_value, 0};
  }
  std::uint64_t w = 0;
  put(w, 0, seq_bits, seq_of(m.seq));
  put(w, 4, 3, mode);
  put(w, 7, 3, law);
  put(w, 10, 8, m.faults);
  for (unsigned i = 0; i < reject_count; ++i) put(w, 18u + reject_counter_bits * i, reject_counter_bits, m.rejects[i]);
  put(w, 60, 2, cs);
  return finish(r, w);
}

DecodeStatus decode(const hal::CanFrame& f, Status& out) noexcept {
  std::uint8_t node = 0;
  std::uint64_t w = 0;
  const DecodeStatus s = open(f, Kind::status, node, w);
  if (s != DecodeStatus::ok) return s;
  const auto mode = static_cast<std::uint8_t>(get_u(w, 4, 3));
  const auto law = static_cast<std::uint8_t>(get_u(w, 7, 3));
  if (mode >= mode_count || law >= law_count || get_u(w, 62, 2) != 0u) return DecodeStatus::out_of_range;
  out.vehicle = node;
  out.seq = static_cast<std::uint8_t>(get_u(w, 0, seq_bits));
  out.mode = static_cast<Mode>(mode);
  out.law = static_cast<Law>(law);
  out.faults = static_cast<std::uint8_t>(get_u(w, 10, 8));
  for (unsigned i = 0; i < reject_count; ++i) {
    out.rejects[i] = static_cast<std::uint8_t>(get_u(w, 18u + reject_counter_bits * i, reject_counter_bits));
  }
  out.can_state = static_cast<CanState>(get_u(w, 60, 2));
  return DecodeStatus::ok;
}

}  // namespace proto
