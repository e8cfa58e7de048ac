// STATE_DEV on the hot path: the payload packed and unpacked in place, inline, as two
// little-endian 32-bit words with constant shifts and masks:
//   lo = dx | dy << 15 | (dvx & 3) << 30,   hi = dvx >> 2 | dvy << 13 | seq << 28,
// which is the documented bit layout (messages.hpp, docs/protocol.md). The node's
// period and the step benchmark call these; proto::encode_state_dev and
// proto::decode_state_dev (codec.cpp) are the same functions behind the checked,
// by-value API, so there is one implementation of the layout (tests/unit/protocol
// compare it with the generic bit packing for every code).
//
// Contract: no heap, no floating point, no undefined behaviour for any input; a field's
// code is round-half-up of the Q16 value at the scale's resolution, clamped to
// +-dev_limit (the clamped fields are reported as bits: dx 1, dy 2, dvx 4, dvy 8).
// Cost (Cortex-M4): ~12 instructions per field each way.
#pragma once

#include <array>
#include <bit>
#include <cstdint>

#include "fixed/fixed.hpp"
#include "hal/can_frame.hpp"
#include "protocol/bits.hpp"
#include "protocol/ids.hpp"
#include "protocol/messages.hpp"

namespace proto::wire {

static_assert(std::endian::native == std::endian::little, "STATE_DEV word packing assumes a little-endian CPU");

inline constexpr std::uint32_t kDevMask = (1u << dev_bits) - 1u;
inline constexpr std::uint32_t kStateDevId0 = static_cast<std::uint32_t>(Kind::state_dev) << node_bits;

/// A Q16 raw value as a wire code with `frac` fraction bits (round half up), clamped
/// to +-dev_limit; sets `flag` in `clamped` when clamped. In 32 bits: for a shift
/// s = 16 - frac in [0, 16] the rounded value (v >> s) + bit s-1 fits int32.
[[nodiscard]] constexpr FX_INLINE std::int32_t to_code(std::int32_t raw16, int frac, std::uint8_t flag,
                                                       std::uint8_t& clamped) noexcept {
  const int sh = fx::Dist::frac_bits - frac;
  std::int32_t c = sh <= 0 ? raw16 : (raw16 >> sh) + ((raw16 >> (sh - 1)) & 1);
  if (c > dev_limit || c < -dev_limit) {
    clamped = static_cast<std::uint8_t>(clamped | flag);
    c = c > 0 ? dev_limit : -dev_limit;
  }
  return c;
}

/// code * 2^(16 - frac) for |code| <= dev_limit + 1 (no overflow for frac <= 16).
[[nodiscard]] constexpr FX_INLINE std::int32_t from_code(std::int32_t code, int frac) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(code) << (fx::Dist::frac_bits - frac));
}

/// A 15-bit field as int32 (two's complement, sign-extended).
[[nodiscard]] constexpr FX_INLINE std::int32_t sext15(std::uint32_t v) noexcept {
  return static_cast<std::int32_t>((v & kDevMask) ^ 0x4000u) - 0x4000;
}

/// 1 when |c| == dev_limit (the sender clamped), else 0.
[[nodiscard]] constexpr FX_INLINE std::uint32_t limit_bit(std::int32_t c) noexcept {
  return (c == dev_limit || c == -dev_limit) ? 1u : 0u;
}

/// Write a complete STATE_DEV frame of `vehicle` (1..63, the caller's checked own
/// number) into f: identifier, length, flags and payload. Returns the clamped bits.
constexpr FX_INLINE std::uint8_t pack_state_dev(hal::CanFrame& f, std::uint8_t vehicle, std::uint8_t seq, fx::Dist dx,
                                                fx::Dist dy, fx::Vel dvx, fx::Vel dvy, bool has_velocity,
                                                DevScale sc) noexcept {
  std::uint8_t clamped = 0;
  const auto cx = static_cast<std::uint32_t>(to_code(dx.raw, sc.pos_frac(), 1u, clamped));
  const auto cy = static_cast<std::uint32_t>(to_code(dy.raw, sc.pos_frac(), 2u, clamped));
  std::uint32_t cvx = static_cast<std::uint32_t>(-dev_limit - 1), cvy = cvx;  // "not available"
  if (has_velocity) {
    cvx = static_cast<std::uint32_t>(to_code(dvx.raw, sc.vel_frac(), 4u, clamped));
    cvy = static_cast<std::uint32_t>(to_code(dvy.raw, sc.vel_frac(), 8u, clamped));
  }
  const std::uint32_t lo = (cx & kDevMask) | ((cy & kDevMask) << 15) | ((cvx & 3u) << 30);
  const std::uint32_t hi = ((cvx & kDevMask) >> 2) | ((cvy & kDevMask) << 13) |
                           (static_cast<std::uint32_t>(seq & (seq_modulus - 1u)) << 28);
  f.id = kStateDevId0 | vehicle;
  f.len = frame_length(Kind::state_dev);
  f.extended = false;
  f.remote = false;
  bits::set_payload_words(f, lo, hi);
  return clamped;
}

/// The payload of a STATE_DEV whose header (identifier, length, classical data frame)
/// the caller checked: into `out` (vehicle from the identifier's node field). ok, or
/// out_of_range for a missing position or half a velocity (`out` unspecified then).
constexpr FX_INLINE DecodeStatus unpack_state_dev(const hal::CanFrame& f, DevScale sc, StateDev& out) noexcept {
  const std::array<std::uint32_t, 2> words = bits::payload_words(f);
  const std::uint32_t lo = words[0], hi = words[1];
  constexpr std::int32_t na = -dev_limit - 1;
  const std::int32_t cx = sext15(lo);
  const std::int32_t cy = sext15(lo >> 15);
  const std::int32_t cvx = sext15((lo >> 30) | (hi << 2));
  const std::int32_t cvy = sext15(hi >> 13);
  if (cx == na || cy == na) return DecodeStatus::out_of_range;  // position is mandatory
  const bool has_v = cvx != na;
  if (has_v != (cvy != na)) return DecodeStatus::out_of_range;
  out.vehicle = static_cast<std::uint8_t>(f.id & ((1u << node_bits) - 1u));
  out.seq = static_cast<std::uint8_t>(hi >> 28);
  out.dx = fx::Dist::from_raw(from_code(cx, sc.pos_frac()));
  out.dy = fx::Dist::from_raw(from_code(cy, sc.pos_frac()));
  out.has_velocity = has_v;
  std::uint32_t lim = limit_bit(cx) | (limit_bit(cy) << 1);
  if (has_v) {
    out.dvx = fx::Vel::from_raw(from_code(cvx, sc.vel_frac()));
    out.dvy = fx::Vel::from_raw(from_code(cvy, sc.vel_frac()));
    lim |= (limit_bit(cvx) << 2) | (limit_bit(cvy) << 3);
  } else {
    out.dvx = out.dvy = fx::Vel::from_raw(0);
  }
  out.at_limit = static_cast<std::uint8_t>(lim);
  return DecodeStatus::ok;
}

/// A standard data frame with a STATE_DEV identifier of a vehicle (1..63) and 8 bytes.
[[nodiscard]] constexpr FX_INLINE bool is_state_dev_frame(const hal::CanFrame& f) noexcept {
  const std::uint32_t node = f.id - kStateDevId0;
  return !f.extended && !f.remote && node >= min_vehicle && node <= max_vehicle &&
         f.len == frame_length(Kind::state_dev);
}

}  // namespace proto::wire
