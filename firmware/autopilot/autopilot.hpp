// Aircraft inner loop (issue 11, docs/uav.md "Autopilot"): a nonzero-set-point LQR with
// integral action, in fixed point, one step per autopilot period.
//
// Per step (the same order as the host oracle design::AutopilotDouble):
//   1. the formation law's (v_dot, omega) are integrated into the speed and heading
//      commands: v_cmd += v_dot T (clamped to [v_cmd_min, v_cmd_max]),
//      psi_cmd += omega T (wrapped to (-pi, pi]);
//   2. the perturbation state about trim, in Q11.20:
//      x = [u-u*, v, w-w*, p, q, r, phi, theta-theta*, wrap(psi-psi_cmd), h-h_ref];
//      set point y* = [v_cmd - V*, (psi: in the wrapped error), 0, h_cmd - h_ref];
//   3. du = N y* - Kx x - Kxi xi: 4 x (10 + 4 + 2) products 32x32 -> 64 bits summed
//      exactly in plain int64 (no saturation: validate() bounds every row of gains,
//      sum |raw| < 2^32, so with |operand| <= 2^31 no partial sum reaches 2^63), rounded
//      once into Q2.29 (surfaces, rad) / the throttle;
//   4. controls = trim + du, clamped to +-surface_max and [throttle_min, throttle_max];
//   5. the integrators xi += T [speed - v_cmd, wrap(course - psi_cmd), v, h - h_cmd],
//      each clamped to +-xi_max (anti-windup).
// The gains come from the host design (design::make_autopilot_config): the paper's
// NZSP, du = X22 y* - Kx (x - X12 y*) - Kxi xi with N = X22 + Kx X12; the psi column of
// N equals that of Kx, which is why the heading enters only as the wrapped error.
//
// Numbers: states and set points Q11.20 (+-2048 m/s, rad/s, rad, m; saturating),
// gains Q7.24 (+-128), the commands in 64 bits (v_cmd Q32, psi_cmd Q3.60), the
// integrators in 64 bits with 32 fraction bits, narrowed to Q11.20 for the product.
// Contract: no heap, no exceptions, no floating point, no division; errors are values.
// Cost: 64 32x32 multiply-accumulates per step (docs/performance.md, "Autopilot step").
#pragma once

#include <array>
#include <cstdint>

#include "fixed/fixed.hpp"

namespace fa {

inline constexpr int kStates = 10;   ///< [u v w p q r phi theta psi h]
inline constexpr int kOutputs = 4;   ///< [V psi v h]
inline constexpr int kInputs = 4;    ///< [de da dr dt]
enum StateIndex : int { sU = 0, sV, sW, sP, sQ, sR, sPhi, sTheta, sPsi, sH };
enum OutputIndex : int { oV = 0, oPsi, oSide, oH };
enum InputIndex : int { iDe = 0, iDa, iDr, iDt };

using ApValue = fx::Q<20>;  ///< a perturbation or set point: Q11.20
using ApGain = fx::Q<24>;   ///< a gain: Q7.24, +-128, 6e-8 resolution

enum class ApConfigError : std::uint8_t {
  Ok = 0,
  RateOutOfRange,  ///< rate_hz not in [1, 10000]
  BadPeriod,       ///< period not > 0
  BadLimits,       ///< surface_max <= 0, throttle range empty or outside [0, 1], v_cmd range empty
  BadIntegrator,   ///< an xi_max < 0
  GainsTooLarge,   ///< a row of the used gains [n_V n_h kx kxi] has sum |raw| >= 2^32 (sum |gain|
                   ///< >= 256): the step's plain 64-bit sum could overflow (header, step 3)
};

/// Everything the autopilot needs (produced on the host by design::make_autopilot_config).
struct AutopilotConfig {
  std::uint32_t rate_hz{100};
  fx::Coef period{};                        ///< T = 1 / rate_hz (s)
  // trim
  fx::Vel u_trim{}, w_trim{}, speed_trim{};  ///< body u*, w* and V* (m/s)
  fx::Angle theta_trim{};
  fx::Dist h_ref{};                          ///< the trim altitude (m): x_h = h - h_ref
  std::array<fx::Angle, 3> surface_trim{};   ///< de*, da*, dr* (rad)
  fx::Unit throttle_trim{};
  // gains
  std::array<std::array<ApGain, kStates>, kInputs> kx{};
  std::array<std::array<ApGain, kOutputs>, kInputs> kxi{};
  std::array<std::array<ApGain, kOutputs>, kInputs> n{};  ///< columns V and h used
  // limits
  fx::Angle surface_max{};
  fx::Unit throttle_min{}, throttle_max{};
  fx::Vel v_cmd_min{}, v_cmd_max{};
  std::array<ApValue, kOutputs> xi_max{};

  [[nodiscard]] ApConfigError validate() const noexcept;
  friend constexpr bool operator==(const AutopilotConfig&, const AutopilotConfig&) = default;
};

/// One period's measurements and the formation law's commands.
struct AutopilotInput {
  fx::Vel u{}, v{}, w{};              ///< body velocity (m/s)
  fx::Rate p{}, q{}, r{};             ///< body rates (rad/s)
  fx::Angle phi{}, theta{}, psi{};    ///< Euler angles (rad)
  fx::Dist h{};                       ///< altitude (m)
  fx::Vel speed{};                    ///< horizontal ground speed (m/s)
  fx::Angle course{};                 ///< ground-track direction (rad)
  fx::Accel v_dot{};                  ///< formation law: speed rate (m/s^2)
  fx::Rate omega{};                   ///< formation law: turn rate (rad/s)
};

enum AutopilotFlag : std::uint8_t {
  kSatDe = 1u << 0, kSatDa = 1u << 1, kSatDr = 1u << 2, kSatDt = 1u << 3,
  kVcmdClamped = 1u << 4,
  kApUnconfigured = 1u << 7,
};

struct AutopilotOutput {
  std::array<fx::Angle, 3> surface{};  ///< de, da, dr (rad)
  fx::Unit throttle{};                 ///< 0..1
  fx::Vel v_cmd{};                     ///< the speed command used (m/s)
  fx::Angle psi_cmd{};                 ///< the heading command used (rad)
  std::uint8_t flags{0};
  friend constexpr bool operator==(const AutopilotOutput&, const AutopilotOutput&) = default;
};

class Autopilot {
 public:
  constexpr Autopilot() noexcept = default;
  /// Validate and adopt `cfg`; on error keep the previous configuration and state.
  ApConfigError configure(const AutopilotConfig& cfg) noexcept;
  /// Commands start at (v_cmd, psi_cmd), altitude command h_ref, integrators zero.
  void reset(fx::Vel v_cmd, fx::Angle psi_cmd) noexcept;
  /// Altitude command (m); h_ref after configure/reset.
  void set_altitude(fx::Dist h_cmd) noexcept { h_cmd_ = h_cmd; }
  /// One period (header comment). An unconfigured autopilot returns zero controls with
  /// kApUnconfigured set. Never fails.
  AutopilotOutput step(const AutopilotInput& in) noexcept;

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  /// Integrator j with 32 fraction bits.
  [[nodiscard]] std::int64_t integrator_q32(int j) const noexcept { return xi_[static_cast<std::size_t>(j & 3)]; }

 private:
  AutopilotConfig cfg_{};
  std::int64_t v_cmd_{0};    // Q32 m/s
  std::int64_t psi_cmd_{0};  // Q3.60 rad, in (-pi, pi]
  fx::Dist h_cmd_{};
  std::array<std::int64_t, kOutputs> xi_{};  // Q32
  bool configured_{false};
};

}  // namespace fa
