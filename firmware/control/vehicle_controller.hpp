// VehicleController: one vehicle's complete control law, as the node runs it once per
// control period. Composes, on both axes (x and y use the same law independently),
//   rate source  : Measured | Luenberger | PassiveFilter   (own rate)
//   law          : LeaderFollower (Eq. 8) | RateFree (Eqs. 24-28)
//   transform    : flatness transform + limits (Eqs. 2, 10, 11)
// Data flow of step() (docs/control.md, "VehicleController"):
//   1. own rate per axis: measured (vx, vy) | observer prediction | passive filter(x, a_r)
//   2. lead state: the broadcast lead state extrapolated from its tick to this tick
//      (age = tick - lead.tick periods: p += v T + a_r T^2/2, v += a_r T, T = age dt;
//      without it a one-period bus latency leaves a spacing error of v dt, 0.1 DU at
//      10 DU/TU); or the reference itself for the formation lead
//      (LeadSource::Reference); or — if lead_valid is false or the broadcast is older
//      than lead_max_age periods — the lead's ideal slot (x_r - D_lead, v_r), which
//      turns Eq. (8) into pure reference tracking
//   3. (u, w) from the law; 4. (v_dot, omega) from the transform with limits;
//   5. the observer (if used) advances with the measured position and the applied
//      flat input (the limited command mapped back, when a limit was active);
//   6. the state to publish: own measured position and the rate used in the law.
// Contract: no heap, no exceptions, no floating point, no division in step(); cost is
// a few dozen multiplies. An unconfigured controller outputs zero commands with
// kUnconfigured set. Not re-entrant per instance; instances are independent.
#pragma once

#include <array>
#include <cstdint>

#include "control/flatness.hpp"
#include "control/formats.hpp"
#include "control/leader_follower.hpp"
#include "control/luenberger.hpp"
#include "control/passive_filter.hpp"
#include "control/rate_free.hpp"
#include "control/reference.hpp"
#include "fixed/fixed.hpp"

namespace fc {

enum class Law : std::uint8_t { LeaderFollower = 0, RateFree = 1 };
enum class RateSource : std::uint8_t { Measured = 0, Luenberger = 1, PassiveFilter = 2 };
/// Whom the leader-follower law tracks as its lead: the reference (the formation lead,
/// V1 in the paper) or a broadcasting vehicle.
enum class LeadSource : std::uint8_t { Reference = 0, Vehicle = 1 };

enum class ConfigError : std::uint8_t {
  Ok = 0,
  BadEnum,            ///< law / rate_source / lead_source out of range
  RateOutOfRange,     ///< rate_hz not in [1, 10000]
  BadLimits,          ///< a_max, omega_max or v_min not > 0
  BadDirection,       ///< (c0, s0) not a unit vector within 1e-6
  BadLuenberger,      ///< h <= 0 or g <= 0 (only checked when used)
  BadPassive,         ///< alpha not in (0, 1] or c1 <= 0 (only checked when used)
  BadRateFree,        ///< fb not in (0, 1) (only checked when used)
  BadPeriod,          ///< period <= 0
};

/// Everything a vehicle's controller needs, as fixed-point values. Produced on the host
/// by design::make_controller_config (all discretisation is done there).
struct ControllerConfig {
  std::uint32_t rate_hz{100};   ///< the control rate the coefficients were designed for
  fx::Coef period{};            ///< dt = 1 / rate_hz in s (Q1.30), for the lead extrapolation
  std::uint16_t lead_max_age{10};  ///< broadcasts older than this many periods count as lost
  Law law{Law::LeaderFollower};
  RateSource rate_source{RateSource::Measured};
  LeadSource lead_source{LeadSource::Vehicle};
  LfGains lf{};                 ///< Eq. (8) gains (both axes)
  std::array<fx::Dist, 2> ref_offset{};   ///< D per axis: x_r - x in formation (paper's sum of d_j)
  std::array<fx::Dist, 2> lead_offset{};  ///< d per axis: D - D_lead (= D for the formation lead)
  LuenbergerCoef luenberger{};
  PassiveCoef passive{};
  RateFreeCoef rate_free{};
  TransformConfig transform{};

  /// Range checks listed in ConfigError. Cost: a few compares and multiplies.
  [[nodiscard]] ConfigError validate() const noexcept;
};

/// Initial estimator states, per axis (index 0 = x, 1 = y).
struct ControllerInit {
  std::array<fx::Pos, 2> obs_p{};    ///< Luenberger x_hat(0)
  std::array<fx::Vel, 2> obs_v{};    ///< Luenberger rate estimate (0)
  std::array<fx::Pos, 2> filt_z{};   ///< passive-filter state z(0) = (tau/k) phi(0)
  std::array<fx::Q<16>, 2> beta{};   ///< rate-free filter beta(0)
};

/// A vehicle's broadcast state (what a follower receives from its lead).
struct VehicleState {
  fx::Pos x{}, y{};
  fx::Vel vx{}, vy{};
  std::uint32_t tick{0};   ///< the tick at which this state was sampled
};

struct ControllerInput {
  std::uint32_t tick{0};        ///< the shared tick of `ref` (echoed in the output)
  RefSample ref{};              ///< reference at this tick (fc::Reference::sample)
  fx::Pos x{}, y{};             ///< own measured position
  fx::Vel vx{}, vy{};           ///< own measured velocity (used only with Measured)
  VehicleState lead{};          ///< the lead's latest broadcast (ignored for LeadSource::Reference)
  bool lead_valid{true};        ///< false: use the lead's ideal slot (see header comment)
};

/// Extra bits of ControllerOutput::flags beyond LimitFlag.
enum ControllerFlag : std::uint8_t {
  kLeadSubstituted = 1u << 3,   ///< lead_valid false or lead too old: tracked the lead's ideal slot
  kUnconfigured = 1u << 7,      ///< configure() has not succeeded: commands are zero
};

struct ControllerOutput {
  std::uint32_t tick{0};
  fx::Accel v_dot{};            ///< unicycle acceleration command (limited)
  fx::Rate omega{};             ///< unicycle turn-rate command (limited)
  fx::Accel u{}, w{};           ///< flat-space command (before limits)
  VehicleState publish{};       ///< for the followers: measured position, rate used
  std::uint8_t flags{0};        ///< LimitFlag | ControllerFlag bits
};

class VehicleController {
 public:
  constexpr VehicleController() noexcept = default;

  /// Validate and adopt `cfg`, then reset() with `init`. On error the controller keeps
  /// its previous configuration and state. Cost: validate() + reset().
  ConfigError configure(const ControllerConfig& cfg, const ControllerInit& init) noexcept;
  /// Estimator states to `init`, transform direction to the configured (c0, s0).
  void reset(const ControllerInit& init) noexcept;
  /// One control period (see the header comment). Never fails.
  ControllerOutput step(const ControllerInput& in) noexcept;

  [[nodiscard]] bool configured() const noexcept { return configured_; }
  [[nodiscard]] Law law() const noexcept { return law_; }
  [[nodiscard]] RateSource rate_source() const noexcept { return rate_source_; }
  [[nodiscard]] const LuenbergerObserver& observer(int axis) const noexcept { return obs_[axis & 1]; }
  [[nodiscard]] const PassiveFilter& passive_filter(int axis) const noexcept { return pf_[axis & 1]; }
  [[nodiscard]] const RateFreeLaw& rate_free_law(int axis) const noexcept { return rf_[axis & 1]; }

  /// The lead-state extrapolation of step 2 on one axis: (p, v) sampled `age` periods
  /// ago, advanced with acceleration a over T = age * period. Pure; exposed for tests.
  [[nodiscard]] static AxisState extrapolate(AxisState s, fx::Accel a, std::uint32_t age, fx::Coef period) noexcept;

 private:
  LeaderFollowerLaw lf_{};
  LuenbergerCoef obs_coef_{};
  PassiveCoef pf_coef_{};
  RateFreeCoef rf_coef_{};
  FlatnessTransform tf_{};
  std::array<fx::Dist, 2> D_{};                // ref_offset
  std::array<fx::Dist, 2> d_{};                // lead_offset
  std::array<fx::Dist, 2> D_lead_{};           // D - d, for the lead-loss slot
  fx::Coef period_{};
  std::uint16_t lead_max_age_{0};
  std::array<LuenbergerObserver, 2> obs_{};
  std::array<PassiveFilter, 2> pf_{};
  std::array<RateFreeLaw, 2> rf_{};
  Law law_{Law::LeaderFollower};
  RateSource rate_source_{RateSource::Measured};
  LeadSource lead_source_{LeadSource::Vehicle};
  bool configured_{false};
};

// The RAM budget per vehicle (docs/control.md): configuration copy plus state.
static_assert(sizeof(VehicleController) <= 256, "VehicleController must stay within 256 bytes of RAM");

}  // namespace fc
