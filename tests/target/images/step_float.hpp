// The full vehicle control step of step_bench.cpp written plainly in single-precision
// float: the comparison point for the fixed-point firmware core (docs/performance.md,
// "Full vehicle step"). Benchmark code only, never part of firmware/: it is compiled
// into the step_bench image alone (hard-float FPU on the Cortex-M4F, soft float on the
// Cortex-M0+), and the forbidden-symbol check of the core does not see it.
//
// Same laws, same data flow and same frame layout as the fixed step:
//   receive + decode the lead's STATE_DEV -> reference sample -> rate source per axis
//   (measured | Luenberger | passive filter) -> law per axis (leader-follower Eq. 8 |
//   rate-free Eqs. 24-28) -> flatness transform with limits (Eqs. 2, 10, 11) ->
//   Luenberger update with the applied input -> encode + send the own STATE_DEV.
// The integer framing (identifier check, bit packing) is the protocol's own code in
// both steps; only the numbers are float here. Positions are absolute floats (fine
// for the benchmark's 2 s near the origin; a float formation far from the origin
// would lose spacing resolution, which is one reason the core is fixed point).
#pragma once

#include <array>
#include <cstdint>

#include "control/vehicle_controller.hpp"
#include "hal/can_port.hpp"
#include "protocol/messages.hpp"

namespace fbench {

struct Axis2 {
  float v[2]{};
};

/// Configuration in float, converted from the fixed ControllerConfig (outside the
/// measured region).
struct FloatConfig {
  fc::Law law{fc::Law::LeaderFollower};
  fc::RateSource rate_source{fc::RateSource::Measured};
  std::uint16_t lead_max_age{10};
  float dt{0.01f};
  float kp{}, kv{}, cp{}, cv{};
  float D[2]{}, d[2]{}, D_lead[2]{};
  float l1{}, l2{}, h{}, g{};           // Luenberger
  float alpha{}, c1{}, c2{};            // passive filter
  float fb{}, gb{}, g_eps{}, g_beta{};  // rate-free
  float a_max{}, omega_max{}, v_min{}, c0{}, s0{};
  // reference: p = x0 + v0 t + a t^2 / 2 per axis, t = n dt
  float ref_x0[2]{}, ref_v0[2]{}, ref_a[2]{};
  // frames
  std::uint8_t id{2}, lead_id{1};
  float pos_lsb{}, vel_lsb{};  // wire LSB in units (2^-pos_frac, 2^-vel_frac)
  float pos_inv{}, vel_inv{};  // 1 / LSB
};

/// Estimator and transform state (the float counterpart of fc::VehicleController's).
struct FloatState {
  float obs_p[2]{}, obs_v[2]{};
  float z[2]{};
  float beta[2]{};
  float c{}, s{};
};

struct FloatOut {
  float v_dot{}, omega{}, u{}, w{};
  float pub_x{}, pub_y{}, pub_vx{}, pub_vy{};
  std::uint8_t flags{0};
};

/// From the fixed configuration (same numbers, converted to float).
/// D_lead: the lead's slot offset (the fixed controller no longer needs it: it works
/// with the lead's deviation); lead frames older than lead_max_age periods count as lost.
[[nodiscard]] FloatConfig make_config(const fc::ControllerConfig& c, const fc::ReferenceConfig& r,
                                      proto::DevScale sc, std::uint8_t id, std::uint8_t lead_id,
                                      const std::array<fx::Dist, 2>& D_lead, std::uint16_t lead_max_age) noexcept;
/// init is relative to the first position (x0, y0), as fc::ControllerInit is.
void reset(const FloatConfig& c, FloatState& s, const fc::ControllerInit& init, float x0, float y0) noexcept;

/// FloatOut::flags bit: no usable lead frame this step (the lead's ideal slot was tracked).
inline constexpr std::uint8_t kLeadSubstituted = 1u << 3;

/// One full step: port.receive (lead frame, if any) ... port.send (own frame).
/// x, y, vx, vy: own measurement.
FloatOut step(const FloatConfig& c, FloatState& s, hal::CanPort& port, std::uint32_t tick, float x, float y,
              float vx, float vy) noexcept;

/// Fixed-point raw values to float, for the conversion of inputs and the comparison.
[[nodiscard]] float q16(std::int32_t raw) noexcept;
[[nodiscard]] float q24(std::int32_t raw) noexcept;  ///< a Q7.24 raw value (fx::Rate)
[[nodiscard]] float pos(fx::Pos p) noexcept;

}  // namespace fbench
