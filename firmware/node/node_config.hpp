// Static configuration of one vehicle node (docs/node.md, "Configuration").
//
// Plain data, meant to live in flash as a `constexpr`/`const` object (the node keeps a
// reference to it, not a copy). The host builds it from a scenario
// (host_sim/vehicle/node_config_builder.hpp); a target image writes it as a literal.
// validate() is the start-up check: it is constexpr, so a literal configuration can be
// checked at build time with
//     static_assert(kConfig.validate() == fnode::NodeConfigError::ok);
// and the node checks it again at construction (a node with an invalid configuration
// never commands anything but zero and reports fault::config_error).
//
// Contract: no heap, no floating point; validate() costs a few dozen compares plus
// fc::ControllerConfig::validate() (a few multiplies).
#pragma once

#include <cstdint>
#include <type_traits>

#include "control/reference.hpp"
#include "control/vehicle_controller.hpp"
#include "protocol/ids.hpp"
#include "protocol/messages.hpp"
#include "protocol/secoc.hpp"
#include "protocol/seq_tracker.hpp"

namespace fnode {

/// Most received frames one step() takes from the formation port (the RX budget is
/// configurable up to this; the rest waits for the next period).
inline constexpr std::uint16_t max_rx_budget = 64;
/// Largest age (in ticks) a state frame's 4-bit counter can express unambiguously.
inline constexpr std::uint8_t max_frame_age_limit = proto::seq_modulus / 2 - 1;  // 7
/// Largest blend / hold / timeout length, in ticks (keeps the blend weight's
/// reciprocal exact to < 2^-16 and every tick difference far from wrap-around).
inline constexpr std::uint32_t max_ticks_limit = 65535;

static_assert(max_frame_age_limit == 7, "a 4-bit counter resolves ages 0..7");

/// Vehicle number of "no vehicle": the lead is the reference / there is no lead's lead.
inline constexpr std::uint8_t no_vehicle = 0;

enum class NodeConfigError : std::uint8_t {
  ok = 0,
  bad_id,              ///< id not in 1..63
  bad_lead,            ///< lead == id, or lead > 63
  bad_lead_lead,       ///< lead_lead == id or == lead, > 63, or set while lead is the reference
  controller,          ///< fc::ControllerConfig::validate() failed (see controller_error())
  reference,           ///< fc::ReferenceConfig::validate() failed
  rate_mismatch,       ///< reference.rate_hz != controller.rate_hz
  bad_timeout,         ///< lead_timeout_ticks or sensor_timeout_ticks not in 1..max_ticks_limit
  bad_hold,            ///< hold_ticks > max_ticks_limit
  bad_blend,           ///< blend_ticks not in 1..max_ticks_limit
  bad_frame_age,       ///< max_frame_age_ticks > max_frame_age_limit
  bad_status_period,   ///< status_period_ticks or ref_check_period_ticks not in 1..max_ticks_limit
  bad_rx_budget,       ///< rx_budget not in 1..max_rx_budget
};

[[nodiscard]] constexpr const char* to_string(NodeConfigError e) noexcept {
  switch (e) {
    case NodeConfigError::ok: return "ok";
    case NodeConfigError::bad_id: return "bad_id";
    case NodeConfigError::bad_lead: return "bad_lead";
    case NodeConfigError::bad_lead_lead: return "bad_lead_lead";
    case NodeConfigError::controller: return "controller";
    case NodeConfigError::reference: return "reference";
    case NodeConfigError::rate_mismatch: return "rate_mismatch";
    case NodeConfigError::bad_timeout: return "bad_timeout";
    case NodeConfigError::bad_hold: return "bad_hold";
    case NodeConfigError::bad_blend: return "bad_blend";
    case NodeConfigError::bad_frame_age: return "bad_frame_age";
    case NodeConfigError::bad_status_period: return "bad_status_period";
    case NodeConfigError::bad_rx_budget: return "bad_rx_budget";
  }
  return "?";
}

struct NodeConfig {
  // ---- identity and topology
  std::uint8_t id{1};                   ///< this vehicle, 1..63
  std::uint8_t lead{no_vehicle};        ///< the lead vehicle, or no_vehicle: the reference
  std::uint8_t lead_lead{no_vehicle};   ///< the lead's own lead (substitute when the lead
                                        ///< is lost), or no_vehicle: none / the reference

  // ---- the law and the shared reference
  /// The law (gains, the slot offset D = ref_offset, estimator, limits). The lead is
  /// the node's business alone (lead, lead_lead and the timing below): the controller
  /// takes the lead's deviation as the node chose it.
  fc::ControllerConfig controller{};
  /// Initial estimator states, relative to the first position sample and slot (the
  /// controller starts its estimators at its first step; the node restarts it at its
  /// first sensor sample). A node does not know where it starts; the simulator's
  /// perturbations are differences anyway.
  fc::ControllerInit init{};
  fc::ReferenceConfig reference{};      ///< the shared reference polynomial
  std::uint32_t t0_tick{0};             ///< SYNC tick at which the reference's t = 0
  proto::DevScale scale{proto::DevScale::nondimensional()};  ///< deviation-frame resolution
  std::uint32_t ref_check{0};           ///< expected proto::reference_check() value
  bool check_reference{false};          ///< compare received REF_CHECK frames with ref_check

  // ---- timing, all in control periods (ticks)
  std::uint32_t lead_timeout_ticks{10};   ///< lead lost when its last accepted frame is older
  std::uint32_t hold_ticks{20};           ///< after the loss: keep the lead's last deviation
                                          ///< (extrapolate along the reference) this long
  std::uint32_t blend_ticks{25};          ///< every switch of the lead source ramps linearly
                                          ///< over this many ticks (1: switch at once)
  std::uint8_t max_frame_age_ticks{4};    ///< a state frame whose counter says it is older
                                          ///< is rejected as stale (counter = sender's tick)
  bool check_frame_age{true};             ///< false when the nodes do not share the tick
  std::uint32_t sensor_timeout_ticks{5};  ///< no new sensor sample this long: fault mode
  std::uint32_t status_period_ticks{20};  ///< one STATUS every this many ticks, in the ticks
                                          ///< with tick mod period = id mod period (plus one
                                          ///< at each mode change): docs/protocol.md section 9
  std::uint32_t ref_check_period_ticks{100};  ///< one REF_CHECK (when check_reference), same phase rule
  std::uint16_t rx_budget{32};            ///< frames taken from the port per step()

  // ---- authentication (docs/security.md): the pre-shared key lives here, never on the bus
  /// enabled: every STATE_DEV is followed by its AUTH frame, and a lead's STATE_DEV is used
  /// only once its AUTH frame verifies (a forged or replayed one is counted as a spoof).
  secoc::AuthConfig auth{};

  /// The start-up check (see the file comment). Returns the first failing rule.
  [[nodiscard]] constexpr NodeConfigError validate() const noexcept;
  /// fc::ConfigError of the controller part (Ok unless validate() says controller).
  [[nodiscard]] fc::ConfigError controller_error() const noexcept { return controller.validate(); }
};

// constexpr validation cannot call the out-of-line ControllerConfig::validate() in a
// constant expression; that one check happens at run time (VehicleNode's constructor),
// everything else is visible to static_assert through validate_static().
[[nodiscard]] constexpr NodeConfigError validate_static(const NodeConfig& c) noexcept {
  const auto vehicle_ok = [](std::uint8_t v) { return v >= proto::min_vehicle && v <= proto::max_vehicle; };
  if (!vehicle_ok(c.id)) return NodeConfigError::bad_id;
  if (c.lead == c.id || c.lead > proto::max_vehicle) return NodeConfigError::bad_lead;
  if (c.lead_lead != no_vehicle &&
      (c.lead == no_vehicle || c.lead_lead == c.id || c.lead_lead == c.lead || c.lead_lead > proto::max_vehicle)) {
    return NodeConfigError::bad_lead_lead;
  }
  if (c.reference.validate() != fc::ReferenceError::Ok) return NodeConfigError::reference;
  if (c.reference.rate_hz != c.controller.rate_hz) return NodeConfigError::rate_mismatch;
  if (c.lead_timeout_ticks < 1 || c.lead_timeout_ticks > max_ticks_limit || c.sensor_timeout_ticks < 1 ||
      c.sensor_timeout_ticks > max_ticks_limit) {
    return NodeConfigError::bad_timeout;
  }
  if (c.hold_ticks > max_ticks_limit) return NodeConfigError::bad_hold;
  if (c.blend_ticks < 1 || c.blend_ticks > max_ticks_limit) return NodeConfigError::bad_blend;
  if (c.max_frame_age_ticks > max_frame_age_limit) return NodeConfigError::bad_frame_age;
  if (c.status_period_ticks < 1 || c.status_period_ticks > max_ticks_limit || c.ref_check_period_ticks < 1 ||
      c.ref_check_period_ticks > max_ticks_limit) {
    return NodeConfigError::bad_status_period;
  }
  if (c.rx_budget < 1 || c.rx_budget > max_rx_budget) return NodeConfigError::bad_rx_budget;
  return NodeConfigError::ok;
}

constexpr NodeConfigError NodeConfig::validate() const noexcept {
  const NodeConfigError e = validate_static(*this);
  if (e != NodeConfigError::ok) return e;
  if (!std::is_constant_evaluated() && controller.validate() != fc::ConfigError::Ok) return NodeConfigError::controller;
  // The commanded turn rate must fit the ACTUATOR frame (+-8 rad/s at 2^-24).
  if (controller.transform.omega_max.raw > proto::act_limit) return NodeConfigError::controller;
  return NodeConfigError::ok;
}

}  // namespace fnode
