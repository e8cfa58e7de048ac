// CAN identifier scheme of the formation protocol (docs/protocol.md, "Identifiers").
//
// Contract:
//  - Classical CAN, 11-bit identifiers only. An identifier is
//        id = function_code << 6 | node          (function_code 0..31, node 0..63)
//    so a lower function code wins arbitration against every frame of a higher one,
//    and within one function code the lower node number wins.
//  - Function codes follow urgency: SYNC (1) < vehicle state (2..4) < simulator
//    sensors/actuators (5..7) < reference check (8) < status/heartbeat (9).
//    Function code 0 and 10..31 are reserved; identifier 0x000 is never used.
//  - Node 0 is the formation's SYNC master (the world process in the simulator);
//    vehicles are numbered 1..63 (max_vehicle). Sensor frames carry the number of the
//    vehicle they are addressed to; every other per-vehicle frame carries its sender.
//  - Everything here is constexpr, noexcept, allocation-free and division-free.
#pragma once

#include <cstdint>

namespace proto {

/// Frame kinds; the enumerator value is the identifier's function code.
enum class Kind : std::uint8_t {
  sync = 1,           ///< formation tick (one frame per control period, node 0 only)
  state_dev = 2,      ///< vehicle state as deviation from its formation slot (cases 2-4)
  state_abs_pos = 3,  ///< vehicle position, absolute modulo 2^14 units (case 1)
  state_abs_vel = 4,  ///< vehicle velocity, absolute (case 1)
  sensor_pos = 5,     ///< simulator world -> vehicle: measured position
  sensor_vel = 6,     ///< simulator world -> vehicle: measured velocity
  actuator = 7,       ///< vehicle -> simulator world: commanded v_dot, omega
  ref_check = 8,      ///< check value of the shared reference (low rate)
  status = 9,         ///< heartbeat: mode, law, faults, rejection counters
};

inline constexpr std::uint8_t first_function_code = 1;
inline constexpr std::uint8_t last_function_code = 9;
inline constexpr unsigned node_bits = 6;
inline constexpr std::uint8_t sync_master_node = 0;
inline constexpr std::uint8_t min_vehicle = 1;
inline constexpr std::uint8_t max_vehicle = 63;
static_assert(max_vehicle < (1u << node_bits), "vehicle numbers must fit the node field");
static_assert((last_function_code + 1u) << node_bits <= 0x800u, "identifiers must fit 11 bits");

/// Who transmits a kind: decides which node numbers are legal and what a spoof is.
enum class Sender : std::uint8_t {
  sync_master,  ///< node 0 only
  vehicle,      ///< the vehicle whose number is in the identifier
  world,        ///< the simulator world; the identifier names the addressed vehicle
  any_node,     ///< node 0 (SYNC master) or the vehicle whose number is in the identifier
};

[[nodiscard]] constexpr Sender sender_of(Kind k) noexcept {
  switch (k) {
    case Kind::sync: return Sender::sync_master;
    case Kind::sensor_pos:
    case Kind::sensor_vel: return Sender::world;
    case Kind::ref_check: return Sender::any_node;
    case Kind::state_dev:
    case Kind::state_abs_pos:
    case Kind::state_abs_vel:
    case Kind::actuator:
    case Kind::status: break;
  }
  return Sender::vehicle;
}

/// Data length (bytes) of each kind; every kind has exactly one legal length.
[[nodiscard]] constexpr std::uint8_t frame_length(Kind k) noexcept {
  switch (k) {
    case Kind::sync: return 4;
    case Kind::ref_check: return 6;
    case Kind::state_dev:
    case Kind::state_abs_pos:
    case Kind::state_abs_vel:
    case Kind::sensor_pos:
    case Kind::sensor_vel:
    case Kind::actuator:
    case Kind::status: break;
  }
  return 8;
}

/// Whether `node` is a legal node number for kind `k`.
[[nodiscard]] constexpr bool node_valid(Kind k, std::uint8_t node) noexcept {
  switch (sender_of(k)) {
    case Sender::sync_master: return node == sync_master_node;
    case Sender::any_node: return node <= max_vehicle;
    case Sender::vehicle:
    case Sender::world: break;
  }
  return node >= min_vehicle && node <= max_vehicle;
}

[[nodiscard]] constexpr bool kind_valid(std::uint8_t function_code) noexcept {
  return function_code >= first_function_code && function_code <= last_function_code;
}

struct IdResult {
  std::uint16_t id{0};  ///< the 11-bit identifier; 0 (never a protocol id) when !ok
  bool ok{false};
};

/// Identifier of kind `k` for node `node`. Fails (ok == false, id == 0) when the node
/// is not legal for the kind (see node_valid) or `k` is not a defined enumerator.
[[nodiscard]] constexpr IdResult id_of(Kind k, std::uint8_t node) noexcept {
  const auto fc = static_cast<std::uint8_t>(k);
  if (!kind_valid(fc) || !node_valid(k, node)) return {};
  return {static_cast<std::uint16_t>((unsigned{fc} << node_bits) | node), true};
}

enum class IdStatus : std::uint8_t {
  ok = 0,
  not_classical,  ///< extended (29-bit) identifier or above 0x7FF
  unknown_kind,   ///< reserved function code
  bad_node,       ///< node number not legal for the kind (e.g. SYNC from node 5)
};

struct ParsedId {
  IdStatus status{IdStatus::unknown_kind};
  Kind kind{Kind::sync};     ///< meaningful only when status == ok
  std::uint8_t node{0};      ///< meaningful only when status == ok
  [[nodiscard]] constexpr bool ok() const noexcept { return status == IdStatus::ok; }
};

/// Inverse of id_of. `extended` is the frame's IDE flag: 29-bit identifiers are never
/// protocol frames. Every input gives a defined result; cost: a few instructions.
[[nodiscard]] constexpr ParsedId parse_id(std::uint32_t id, bool extended = false) noexcept {
  if (extended || id > 0x7FFu) return {IdStatus::not_classical, Kind::sync, 0};
  const auto fc = static_cast<std::uint8_t>(id >> node_bits);
  const auto node = static_cast<std::uint8_t>(id & ((1u << node_bits) - 1u));
  if (!kind_valid(fc)) return {IdStatus::unknown_kind, Kind::sync, 0};
  const auto k = static_cast<Kind>(fc);
  if (!node_valid(k, node)) return {IdStatus::bad_node, Kind::sync, 0};
  return {IdStatus::ok, k, node};
}

/// True when a received frame with identifier `p` claims to come from vehicle `self`
/// (a frame only `self` may send): receiving one is a spoof, or a second node
/// configured with the same number. Sensor frames addressed to `self` are not spoofs.
[[nodiscard]] constexpr bool claims_sender(const ParsedId& p, std::uint8_t self) noexcept {
  if (!p.ok() || p.node != self) return false;
  const Sender s = sender_of(p.kind);
  return s == Sender::vehicle || s == Sender::any_node;
}

}  // namespace proto
