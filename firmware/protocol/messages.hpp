// Frame layouts of the formation protocol and their pure encode/decode functions.
// docs/protocol.md is the prose version of this header (frame and signal tables, ID
// scheme, counters, staleness rules, bus budget); docs/formation.dbc is generated from
// the same layouts (host_sim/tools/gen_dbc.py) and tests/unit/protocol_dbc checks that
// the two agree bit for bit.
//
// Contract (applies to every function below):
//  - Byte order is little-endian (Intel) for every signal; signed signals are two's
//    complement; bit numbering as in bits.hpp.
//  - encode() never fails on a value: out-of-range numeric values are clamped to the
//    signal's limit and reported in EncodeResult::clamped (bit i = field i in the order
//    listed at each message). Counters (seq, rejection counters) are taken modulo their
//    width, by definition. encode() fails (status != ok, frame all zero) only for an
//    illegal node number or an enumerator outside its defined range.
//  - decode() checks, in this order: classical data frame (no IDE, no RTR), known
//    identifier of the decoder's kind, exact data length, then every field's range and
//    the reserved bits (must be zero). On any failure it returns the reason and leaves
//    `out` untouched: there are no partial writes. Bytes beyond the frame's length are
//    ignored.
//  - No heap, no exceptions, no floating point, no division; each call costs a few
//    dozen instructions (64-bit shifts and masks), independent of the values.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "fixed/fixed.hpp"
#include "hal/can_frame.hpp"
#include "protocol/ids.hpp"

namespace proto {

/// Protocol revision, sent in RefCheck; a node that sees another revision treats it as
/// a reference mismatch.
inline constexpr std::uint8_t protocol_version = 2;  ///< 2: ACTUATOR omega at 2^-24 (was 2^-16)

/// Width of the per-frame sequence counter of every periodic frame except SYNC.
inline constexpr unsigned seq_bits = 4;
inline constexpr std::uint8_t seq_modulus = 1u << seq_bits;

// ------------------------------------------------------------------ results

enum class EncodeStatus : std::uint8_t {
  ok = 0,
  bad_node,   ///< node number not legal for the kind (see ids.hpp node_valid)
  bad_value,  ///< an enumerator outside its defined range
};

struct EncodeResult {
  hal::CanFrame frame{};            ///< valid only when status == ok (all zero otherwise)
  EncodeStatus status{EncodeStatus::ok};
  std::uint8_t clamped{0};          ///< bit i: field i was out of range and clamped
  [[nodiscard]] constexpr bool ok() const noexcept { return status == EncodeStatus::ok; }
};

enum class DecodeStatus : std::uint8_t {
  ok = 0,
  not_classical,  ///< extended identifier or remote frame: never a protocol frame
  unknown_id,     ///< reserved function code or node number not legal for the kind
  wrong_kind,     ///< a valid protocol identifier, but of another kind than the decoder's
  wrong_length,   ///< data length differs from frame_length(kind)
  out_of_range,   ///< a field holds a code outside its range, or a reserved bit is set
};

// ------------------------------------------------------------------ SYNC (kind 1)

/// SYNC, node 0 only, 4 bytes: bits 0..31 tick (uint32, wraps modulo 2^32).
/// In the simulator's lockstep mode every vehicle runs exactly one control period per
/// SYNC; the tick is the formation's time base (t = (tick - t0_tick) * period).
struct Sync {
  std::uint32_t tick{0};
};

// ------------------------------------------------------------------ STATE_DEV (kind 2)

/// Resolution of the deviation frame: LSB = 2^-pos_frac units for dx, dy and
/// 2^-vel_frac units/s for dvx, dvy. A deployment constant (every node on a bus uses
/// the same one; fold it into the reference check). Two presets:
///  - nondimensional(): 2^-14 DU (6.1e-5, range +-1.0 DU), 2^-13 DU/TU (1.2e-4, +-2.0)
///  - metre():          2^-6 m (1.6 cm, +-256 m),   2^-9 m/s (2.0 mm/s, +-32 m/s)
class DevScale {
 public:
  static constexpr int max_frac = 16;  ///< the fx::Dist / fx::Vel resolution

  /// A scale with the given fraction bits; nullopt unless both are in [0, max_frac].
  [[nodiscard]] static constexpr std::optional<DevScale> make(int pos_frac, int vel_frac) noexcept {
    if (pos_frac < 0 || pos_frac > max_frac || vel_frac < 0 || vel_frac > max_frac) return std::nullopt;
    return DevScale(pos_frac, vel_frac);
  }
  [[nodiscard]] static constexpr DevScale nondimensional() noexcept { return DevScale(14, 13); }
  [[nodiscard]] static constexpr DevScale metre() noexcept { return DevScale(6, 9); }

  [[nodiscard]] constexpr int pos_frac() const noexcept { return pos_; }
  [[nodiscard]] constexpr int vel_frac() const noexcept { return vel_; }
  friend constexpr bool operator==(DevScale, DevScale) noexcept = default;

 private:
  constexpr DevScale(int p, int v) noexcept : pos_(static_cast<std::uint8_t>(p)), vel_(static_cast<std::uint8_t>(v)) {}
  std::uint8_t pos_;
  std::uint8_t vel_;
};

inline constexpr unsigned dev_bits = 15;
/// Largest code magnitude of a deviation field; codes +-dev_limit mean "at least this
/// much" (the sender clamped), code -(dev_limit + 1) means "not available".
inline constexpr std::int32_t dev_limit = (1 << (dev_bits - 1)) - 1;

/// The sender's state relative to its formation slot: dx = x - (x_r - D_x),
/// dy = y - (y_r - D_y), dvx = vx - vx_r, dvy = vy - vy_r, where (D_x, D_y) is the
/// sender's slot offset (the paper's sum of d_j) and (x_r, y_r) the shared reference.
/// The velocity is whatever rate the sender's law uses (see Status::law): measured
/// (full state), its Luenberger estimate, or its passive-filter estimate.
/// Layout, 8 bytes: dx 0..14, dy 15..29, dvx 30..44, dvy 45..59 (int15 each), seq 60..63.
/// Field order for clamped/at_limit: dx=bit0, dy=bit1, dvx=bit2, dvy=bit3.
struct StateDev {
  std::uint8_t vehicle{0};  ///< sender, 1..63
  std::uint8_t seq{0};      ///< mod 16; recommended: low 4 bits of the tick of the sample
  fx::Dist dx{};
  fx::Dist dy{};
  fx::Vel dvx{};
  fx::Vel dvy{};
  bool has_velocity{true};  ///< false: dvx, dvy not available (sent as the N/A code, read as 0)
  std::uint8_t at_limit{0}; ///< decode output only: field codes at +-dev_limit (sender clamped)
};

// ------------------------------------------------- wrapped positions (kinds 3 and 5)

/// Positions travel as the low 30 bits of the position in units of 2^-16: they wrap
/// every 2^14 = 16384 units. A receiver recovers differences (wrapped_delta) and
/// absolute positions near a hint (unwrap_position) exactly while the true distance is
/// below 8192 units.
inline constexpr unsigned wrap_bits = 30;
inline constexpr int wrap_frac = 16;
inline constexpr std::uint32_t wrap_mask = (1u << wrap_bits) - 1u;

/// Low 30 bits of p rounded to 2^-16 units.
[[nodiscard]] constexpr std::uint32_t wrap_position(fx::Pos p) noexcept {
  const std::int64_t q16 = fx::shift_round64(p.raw, fx::Pos::frac_bits - wrap_frac);
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(q16) & wrap_mask);
}

/// a - b for two wrapped positions, as the representative in [-8192, 8192) units.
/// Exact when the true difference lies in that interval; aliases by 16384 otherwise.
[[nodiscard]] constexpr fx::Dist wrapped_delta(std::uint32_t a, std::uint32_t b) noexcept {
  const std::uint32_t d = (a - b) & wrap_mask;
  const std::uint32_t sign = 1u << (wrap_bits - 1u);
  return fx::Dist::from_raw(static_cast<std::int32_t>(d ^ sign) - static_cast<std::int32_t>(sign));
}

/// The absolute position whose wrapped code is w and which lies nearest to `hint`
/// (within [-8192, 8192) units of it), at 2^-16 resolution.
[[nodiscard]] constexpr fx::Pos unwrap_position(std::uint32_t w, fx::Pos hint) noexcept {
  const std::int64_t h16 = fx::shift_round64(hint.raw, fx::Pos::frac_bits - wrap_frac);
  const auto hw = static_cast<std::uint32_t>(static_cast<std::uint64_t>(h16) & wrap_mask);
  return fx::Pos::from_raw(fx::shift_round64(h16, wrap_frac - fx::Pos::frac_bits)).plus(wrapped_delta(w, hw));
}

/// Position frame: STATE_ABS_POS (case 1: the sender's own position) and SENSOR_POS
/// (simulator world -> addressed vehicle: measured position).
/// Layout, 8 bytes: x 0..29, y 30..59 (uint30, wrap_position codes), seq 60..63.
template <Kind K>
struct WrappedPos {
  std::uint8_t vehicle{0};  ///< sender (STATE_ABS_POS) or addressee (SENSOR_POS), 1..63
  std::uint8_t seq{0};      ///< mod 16; the pos and vel frames of one sample share it
  std::uint32_t x{0};       ///< wrap_position(x); bits above 29 are ignored on encode
  std::uint32_t y{0};
};
using StateAbsPos = WrappedPos<Kind::state_abs_pos>;
using SensorPos = WrappedPos<Kind::sensor_pos>;

// ----------------------------------------------- absolute velocity (kinds 4 and 6)

inline constexpr unsigned vel_bits = 30;
inline constexpr std::int32_t vel_limit = (1 << (vel_bits - 1)) - 1;  ///< code limit, LSB 2^-16

/// Velocity frame: STATE_ABS_VEL (case 1: the sender's own rate, measured or estimated)
/// and SENSOR_VEL (world -> vehicle: measured velocity). LSB 2^-16 units/s, range
/// +-8192 units/s. Layout, 8 bytes: vx 0..29, vy 30..59 (int30), seq 60..63; code
/// -(vel_limit + 1) in both fields = not available. Field order: vx=bit0, vy=bit1.
template <Kind K>
struct AbsVel {
  std::uint8_t vehicle{0};
  std::uint8_t seq{0};
  fx::Vel vx{};
  fx::Vel vy{};
  bool valid{true};         ///< false: not available (read as 0)
  std::uint8_t at_limit{0}; ///< decode output only
};
using StateAbsVel = AbsVel<Kind::state_abs_vel>;
using SensorVel = AbsVel<Kind::sensor_vel>;

// ------------------------------------------------------------- ACTUATOR (kind 7)

inline constexpr unsigned act_bits = 28;
inline constexpr std::int32_t act_limit = (1 << (act_bits - 1)) - 1;  ///< LSB 2^-16

/// What Actuator::vdot carries (hal::ActuatorCommand::Mode on the wire).
enum class ActuatorMode : std::uint8_t {
  accel_rate = 0,  ///< vdot = v_dot (units/s^2): the paper's inputs, Eq. 1 with v as a state
  speed_rate = 1,  ///< vdot holds the speed set-point v (units/s), for drives that take a speed
};
inline constexpr std::uint8_t actuator_mode_count = 2;

/// Vehicle -> simulator world: the commanded inputs of the unicycle: vdot with LSB 2^-16,
/// range +-2048 (units/s^2 or units/s); omega with LSB 2^-24 (fx::Rate as it is), range
/// +-8 rad/s (a turn-rate limit above it is rejected at configuration).
/// Layout, 8 bytes: vdot 0..27, omega 28..55 (int28), seq 56..59, mode 60..61,
/// reserved 62..63 (0). seq: low 4 bits of the tick whose sensor frames the command was
/// computed from. Field order for clamped/at_limit: vdot=bit0, omega=bit1.
inline constexpr int actuator_omega_frac = 24;  ///< fraction bits of the omega field
struct Actuator {
  std::uint8_t vehicle{0};
  std::uint8_t seq{0};
  ActuatorMode mode{ActuatorMode::accel_rate};
  fx::Accel vdot{};  ///< v_dot (accel_rate); in speed_rate mode the speed set-point v
  fx::Rate omega{};
  std::uint8_t at_limit{0};  ///< decode output only
};

// ------------------------------------------------------------ REF_CHECK (kind 8)

/// Check value of the shared reference (reference.hpp reference_check), sent at low
/// rate by node 0 and/or any vehicle. Layout, 6 bytes: check 0..31 (uint32),
/// version 32..39 (protocol_version of the sender), seq 40..43, reserved 44..47 (0).
struct RefCheck {
  std::uint8_t node{0};  ///< 0 (SYNC master) or a vehicle number
  std::uint8_t seq{0};
  std::uint32_t check{0};
  std::uint8_t version{protocol_version};
};

// --------------------------------------------------------------- STATUS (kind 9)

enum class Mode : std::uint8_t {
  init = 0,            ///< configured, waiting for SYNC / sensors / the reference
  normal = 1,          ///< running the configured law with fresh inputs
  lead_lost = 2,       ///< degraded: the lead's state is stale; holding or extrapolating
  reference_only = 3,  ///< degraded: tracking the reference alone (the paper's case 2)
  fault = 4,           ///< a fault flag latched; commanding the safe input
  safe_stop = 5,       ///< commanded to stop
};
inline constexpr std::uint8_t mode_count = 6;

/// The law the sender runs; says what the velocity in its state frames is.
enum class Law : std::uint8_t {
  full_state = 0,      ///< Eq. 8 with measured rates
  luenberger = 1,      ///< Eq. 19: the velocity sent is the sender's observer estimate
  passive_filter = 2,  ///< Eq. 22: the velocity sent is the sender's filtered estimate
  rate_free = 3,       ///< Eq. 28: needs no lead state; velocity sent is its Eq. 22 estimate
};
inline constexpr std::uint8_t law_count = 4;

/// Fault flag bits of Status::faults.
namespace fault {
inline constexpr std::uint8_t sensor_timeout = 1u << 0;
inline constexpr std::uint8_t sync_lost = 1u << 1;
inline constexpr std::uint8_t lead_stale = 1u << 2;
inline constexpr std::uint8_t ref_mismatch = 1u << 3;
inline constexpr std::uint8_t state_clamped = 1u << 4;     ///< own state frame clamped (deviation beyond range)
inline constexpr std::uint8_t actuator_limited = 1u << 5;  ///< command hit a limit
inline constexpr std::uint8_t bus_error = 1u << 6;         ///< controller error-passive or bus-off seen
inline constexpr std::uint8_t config_error = 1u << 7;
}  // namespace fault

/// Why a received frame was rejected (the status frame's counters, in this order).
enum class Reject : std::uint8_t {
  wrong_length = 0,
  unknown_id = 1,    ///< not a protocol id, extended/remote, or a kind of another decoder
  out_of_range = 2,
  sequence = 3,      ///< counter repeated or backwards (SeqTracker)
  spoof = 4,         ///< claims to come from the receiving vehicle itself
  stale = 5,         ///< data older than the receiver's limit when used
};
inline constexpr std::uint8_t reject_count = 6;
inline constexpr unsigned reject_counter_bits = 7;

enum class CanState : std::uint8_t { error_active = 0, error_warning = 1, error_passive = 2, bus_off = 3 };

/// Heartbeat. Layout, 8 bytes: seq 0..3, mode 4..6, law 7..9, faults 10..17,
/// rejection counters 18..59 (7 bits each, in Reject order, free-running modulo 128),
/// can_state 60..61, reserved 62..63 (0).
struct Status {
  std::uint8_t vehicle{0};
  std::uint8_t seq{0};
  Mode mode{Mode::init};
  Law law{Law::full_state};
  std::uint8_t faults{0};
  std::array<std::uint8_t, reject_count> rejects{};  ///< low 7 bits of each total
  CanState can_state{CanState::error_active};
};

// ------------------------------------------------------------ encode / decode

[[nodiscard]] EncodeResult encode(const Sync& m) noexcept;
[[nodiscard]] EncodeResult encode(const StateDev& m, DevScale s) noexcept;
/// encode() of a STATE_DEV from its fields (the node's hot path: no message struct to
/// build first). Same frame as encode(StateDev{vehicle, seq, dx, dy, dvx, dvy, has_velocity}).
[[nodiscard]] EncodeResult encode_state_dev(std::uint8_t vehicle, std::uint8_t seq, fx::Dist dx, fx::Dist dy,
                                            fx::Vel dvx, fx::Vel dvy, bool has_velocity, DevScale s) noexcept;

/// decode() of a STATE_DEV by value (the node's hot path: the result is built in place,
/// with no zero-initialisation of a message first). msg is meaningful only when
/// status == ok.
struct StateDevResult {
  DecodeStatus status{DecodeStatus::ok};
  StateDev msg{};
};
[[nodiscard]] StateDevResult decode_state_dev(const hal::CanFrame& f, DevScale s) noexcept;
[[nodiscard]] EncodeResult encode(const StateAbsPos& m) noexcept;
[[nodiscard]] EncodeResult encode(const SensorPos& m) noexcept;
[[nodiscard]] EncodeResult encode(const StateAbsVel& m) noexcept;
[[nodiscard]] EncodeResult encode(const SensorVel& m) noexcept;
[[nodiscard]] EncodeResult encode(const Actuator& m) noexcept;
[[nodiscard]] EncodeResult encode(const RefCheck& m) noexcept;
[[nodiscard]] EncodeResult encode(const Status& m) noexcept;

[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Sync& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, StateDev& out, DevScale s) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, StateAbsPos& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, SensorPos& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, StateAbsVel& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, SensorVel& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Actuator& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, RefCheck& out) noexcept;
[[nodiscard]] DecodeStatus decode(const hal::CanFrame& f, Status& out) noexcept;

/// Identifier-level pre-check every decoder runs first: ok when f is a classical data
/// frame with a protocol identifier of kind k and the kind's length. Lets a receiver
/// dispatch on parse_id() and count rejections before choosing a decoder.
[[nodiscard]] DecodeStatus check_frame(const hal::CanFrame& f, Kind k) noexcept;

/// The status-frame counter a decode failure counts against (ok maps to unknown_id;
/// callers count only failures).
[[nodiscard]] constexpr Reject reject_reason(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::wrong_length: return Reject::wrong_length;
    case DecodeStatus::out_of_range: return Reject::out_of_range;
    case DecodeStatus::ok:
    case DecodeStatus::not_classical:
    case DecodeStatus::unknown_id:
    case DecodeStatus::wrong_kind: break;
  }
  return Reject::unknown_id;
}

/// Per-reason rejection totals (saturating at 2^32 - 1) and their wire form.
class RejectCounters {
 public:
  constexpr void bump(Reject r) noexcept {
    auto& c = totals_[static_cast<std::uint8_t>(r) % reject_count];
    if (c != UINT32_MAX) ++c;
  }
  [[nodiscard]] constexpr std::uint32_t total(Reject r) const noexcept {
    return totals_[static_cast<std::uint8_t>(r) % reject_count];
  }
  /// Low 7 bits of each total, for Status::rejects (a monitor differences successive
  /// heartbeats modulo 128).
  [[nodiscard]] constexpr std::array<std::uint8_t, reject_count> wire() const noexcept {
    std::array<std::uint8_t, reject_count> w{};
    for (std::uint8_t i = 0; i < reject_count; ++i) w[i] = static_cast<std::uint8_t>(totals_[i] & 0x7Fu);
    return w;
  }

 private:
  std::array<std::uint32_t, reject_count> totals_{};
};

}  // namespace proto
