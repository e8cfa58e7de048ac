// Aircraft io-bus frames (issue 11, docs/uav.md "Multi-process demo", docs/protocol.md
// section "Aircraft io frames"): the world's aircraft sensor frames to a vehicle and the
// vehicle's control-surface frame back, for the UAV case (Sec. VI.B). They travel on the
// io bus only, beside SENSOR_POS / SENSOR_VEL (the node's position and ground velocity,
// messages.hpp), and never on the formation bus.
//
// Identifiers: function codes 11..15 of the 11-bit scheme of ids.hpp (reserved there for
// extensions; code 10 is the AUTH frame of secoc.hpp, so the two never share an identifier; proto::parse_id still reports them as unknown_kind, so a formation node
// rejects one that reaches it), id = code << 6 | vehicle, vehicle 1..63:
//   AIR_ATT  (11) world -> vehicle: phi, theta, psi    20 bits each, LSB 2^-17 rad, |x| <= pi
//   AIR_RATE (12) world -> vehicle: p, q, r            20 bits each, LSB 2^-16 rad/s (+-8)
//   AIR_VEL  (13) world -> vehicle: u, v, w (air-relative body velocity)
//                                                      20 bits each, LSB 2^-13 m/s (+-64)
//   AIR_ALT  (14) world -> vehicle: h 24 bits LSB 2^-10 m (+-8192), horizontal ground speed
//                 18 bits unsigned LSB 2^-12 m/s (0..64), course 18 bits LSB 2^-15 rad (|x| <= pi)
//   AIR_CTRL (15) vehicle -> world: de, da, dr 15 bits each LSB 2^-14 rad (+-1), throttle
//                 13 bits unsigned LSB 2^-12 (0..1), reserved 2 bits (0)
// Every frame is 8 bytes with a 4-bit seq (low bits of the tick of the sample) in bits
// 60..63; fields from bit 0 in the order listed, little-endian (Intel), as every frame
// of messages.hpp. docs/formation.dbc carries the same layouts (host_sim/tools/gen_dbc.py).
//
// Contract (as messages.hpp): encode() rounds (half up) each value to its LSB and clamps
// it to the field's range, reporting clamped fields in EncodeResult::clamped (bit i =
// field i); it fails only for an illegal vehicle number. decode() checks the classical
// data frame, the identifier's kind and vehicle, the exact length (8), then the ranges:
// the most negative code of a signed field, an angle beyond pi, a throttle above 1 and
// set reserved bits are out_of_range; on failure `out` is untouched. No heap, no
// exceptions, no floating point, no division; a few dozen instructions per call.
#pragma once

#include <array>
#include <cstdint>

#include "fixed/fixed.hpp"
#include "hal/can_frame.hpp"
#include "protocol/messages.hpp"

namespace proto::air {

enum class Kind : std::uint8_t { attitude = 11, rates = 12, body_vel = 13, alt_track = 14, controls = 15 };
inline constexpr std::uint8_t first_code = 11;
inline constexpr std::uint8_t last_code = 15;
inline constexpr std::uint8_t frame_length = 8;
static_assert(first_code > proto::last_function_code, "aircraft frames use the formation protocol's reserved codes");
static_assert((last_code + 1u) << node_bits <= 0x800u, "identifiers must fit 11 bits");

/// Identifier of kind `k` for vehicle `v` (1..63); ok == false otherwise.
[[nodiscard]] constexpr IdResult id_of(Kind k, std::uint8_t v) noexcept {
  if (v < min_vehicle || v > max_vehicle) return {};
  return {static_cast<std::uint16_t>((unsigned{static_cast<std::uint8_t>(k)} << node_bits) | v), true};
}

struct ParsedAirId {
  bool ok{false};
  Kind kind{Kind::attitude};
  std::uint8_t vehicle{0};
};

/// Whether a frame identifier is an aircraft frame (and which, for whom).
[[nodiscard]] constexpr ParsedAirId parse_id(std::uint32_t id, bool extended = false) noexcept {
  if (extended || id > 0x7FFu) return {};
  const auto fc = static_cast<std::uint8_t>(id >> node_bits);
  const auto v = static_cast<std::uint8_t>(id & ((1u << node_bits) - 1u));
  if (fc < first_code || fc > last_code || v < min_vehicle) return {};
  return {true, static_cast<Kind>(fc), v};
}

/// Wire resolutions (fraction bits) and widths, shared with gen_dbc.py (the DBC test
/// checks them against the DBC).
inline constexpr int att_frac = 17, rate_frac = 16, vel_frac = 13, h_frac = 10, speed_frac = 12, course_frac = 15,
                     surface_frac = 14, throttle_frac = 12;
inline constexpr unsigned att_bits = 20, rate_bits = 20, vel_bits = 20, h_bits = 24, speed_bits = 18, course_bits = 18,
                          surface_bits = 15, throttle_bits = 13;

struct Attitude {
  std::uint8_t vehicle{0}, seq{0};
  fx::Angle phi{}, theta{}, psi{};
};
struct Rates {
  std::uint8_t vehicle{0}, seq{0};
  fx::Rate p{}, q{}, r{};
};
struct BodyVel {
  std::uint8_t vehicle{0}, seq{0};
  fx::Vel u{}, v{}, w{};
};
struct AltTrack {
  std::uint8_t vehicle{0}, seq{0};
  fx::Dist h{};
  fx::Vel speed{};     ///< >= 0
  fx::Angle course{};
};
struct Controls {
  std::uint8_t vehicle{0}, seq{0};
  std::array<fx::Angle, 3> surface{};  ///< de, da, dr (rad)
  fx::Unit throttle{};                 ///< 0..1
};

[[nodiscard]] EncodeResult encode(const Attitude& m) noexcept;
[[nodiscard]] EncodeResult encode(const Rates& m) noexcept;
[[nodiscard]] EncodeResult encode(const BodyVel& m) noexcept;
[[nodiscard]] EncodeResult encode(const AltTrack& m) noexcept;
[[nodiscard]] EncodeResult encode(const Controls& m) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Attitude& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Rates& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, BodyVel& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, AltTrack& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Controls& out) noexcept;

}  // namespace proto::air
