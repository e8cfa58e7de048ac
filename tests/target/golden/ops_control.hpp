// Golden-vector ops for firmware/control: each law's step and the VehicleController.
// Stateless laws are pure ops over random inputs; stateful ones are sequence ops over a
// static fixture instance (reset, then one step per recorded vector). The vehicle
// controller's sets are recorded along a closed-loop run on the host (a follower and
// its lead on the RK4 unicycle plant, tests/target/gen/golden_drivers.hpp).
//
// The configurations below are fixtures, written as raw fixed-point values with the
// physical design they were computed from (dt = 0.01 s, the formulas of the law
// headers); they need not be optimal, only valid and stable, since what the vectors
// check is that the target computes exactly what the host computes.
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
#include "control/vehicle_controller.hpp"
#include "fixed/fixed.hpp"
#include "golden/golden.hpp"

// ------------------------------------------------------------------ codecs of the control types
template <>
struct golden::Codec<fc::Hi32> : golden::Fields<&fc::Hi32::raw> {};
template <>
struct golden::Codec<fc::AxisState> : golden::Fields<&fc::AxisState::p, &fc::AxisState::v> {};
template <>
struct golden::Codec<fc::RefAxisSample>
    : golden::Fields<&fc::RefAxisSample::p, &fc::RefAxisSample::v, &fc::RefAxisSample::a> {};
template <>
struct golden::Codec<fc::RefSample> : golden::Fields<&fc::RefSample::axis> {};
template <>
struct golden::Codec<fc::LfGains> : golden::Fields<&fc::LfGains::kp, &fc::LfGains::kv, &fc::LfGains::cp, &fc::LfGains::cv> {};
template <>
struct golden::Codec<fc::InvSqrt> : golden::Fields<&fc::InvSqrt::y, &fc::InvSqrt::k> {};
template <>
struct golden::Codec<fc::TransformResult>
    : golden::Fields<&fc::TransformResult::v_dot, &fc::TransformResult::omega, &fc::TransformResult::c,
                     &fc::TransformResult::s, &fc::TransformResult::v, &fc::TransformResult::flags> {};
template <>
struct golden::Codec<fc::VehicleState>
    : golden::Fields<&fc::VehicleState::x, &fc::VehicleState::y, &fc::VehicleState::vx, &fc::VehicleState::vy,
                     &fc::VehicleState::tick> {};
template <>
struct golden::Codec<fc::ControllerInput>
    : golden::Fields<&fc::ControllerInput::tick, &fc::ControllerInput::ref, &fc::ControllerInput::x,
                     &fc::ControllerInput::y, &fc::ControllerInput::vx, &fc::ControllerInput::vy,
                     &fc::ControllerInput::lead, &fc::ControllerInput::lead_valid> {};
template <>
struct golden::Codec<fc::ControllerOutput>
    : golden::Fields<&fc::ControllerOutput::tick, &fc::ControllerOutput::v_dot, &fc::ControllerOutput::omega,
                     &fc::ControllerOutput::u, &fc::ControllerOutput::w, &fc::ControllerOutput::publish,
                     &fc::ControllerOutput::flags> {};

namespace golden::control {

// ------------------------------------------------------------------ fixture configurations

/// Eq. (8), case 4 with poles -1, -2 (K = 2, V = 3, w = 0.5): kp = cp = 1, kv = cv = 1.5.
inline constexpr fc::LfGains kLf{fx::Gain::from_raw(65536), fx::Gain::from_raw(98304), fx::Gain::from_raw(65536),
                                 fx::Gain::from_raw(98304)};
/// Discrete Luenberger predictor, error poles exp(-5 dt), exp(-6 dt): l1 = 0.10701,
/// l2 = 0.28402 /s, h = dt, g = dt^2 / 2.
inline constexpr fc::LuenbergerCoef kLuenberger{fx::Coef::from_raw(114896863), fc::RateGain::from_raw(297814),
                                                fx::Coef::from_raw(10737418), fx::Coef::from_raw(53687)};
/// Passive filter tau = 5 /s: alpha = 1 - exp(-tau dt), c1 = 5.1271 /s, c2 = 0.20004 s.
inline constexpr fc::PassiveCoef kPassive{fx::Coef::from_raw(52367007), fc::RateGain::from_raw(5376164),
                                          fc::TimeCoef::from_raw(3356142)};
/// Rate-free law, poles -1, -2, -3: tau1 = 6, gamma = 1, k1 = sqrt(10):
/// fb = exp(-tau1 dt), gb = k1 (1 - fb) / tau1, g_eps = 11, g_beta = k1 tau1.
inline constexpr fc::RateFreeCoef kRateFree{fx::Coef::from_raw(1011211968), fc::TimeCoef::from_raw(514939),
                                            fx::Gain::from_raw(720896), fx::Gain::from_raw(1243458)};
/// Paper limits: a_max = 1.2, omega_max = pi/2, v_min = 0.05, heading 0.
inline constexpr fc::TransformConfig kTransform{fx::Accel::from_raw(78643), fx::Rate::from_raw(102944),
                                                fx::Vel::from_raw(3277), fx::Unit::from_raw(1 << 30),
                                                fx::Unit::from_raw(0)};
/// The paper's reference at 100 Hz: x_r = t/2 + t^2/2, y_r = 0 (V = 0.005 per tick
/// with 69 fraction bits, A = 1e-4 per tick^2 with 75).
inline constexpr fc::ReferenceConfig kReference{
    100,
    {fc::RefAxisConfig{fx::Pos{}, 2951479051793528320, 3777893186295716352, 69, 75},
     fc::RefAxisConfig{fx::Pos{}, 0, 0, 32, 32}}};

/// A follower (slot (-0.1, 0.1) behind its lead: D = d = (0.1, -0.1)) or, with
/// LeadSource::Reference, the formation lead (D = d = 0).
[[nodiscard]] constexpr fc::ControllerConfig controller_config(fc::Law law, fc::RateSource rs,
                                                               fc::LeadSource ls) noexcept {
  fc::ControllerConfig c{};
  c.rate_hz = 100;
  c.period = fx::Coef::from_raw(10737418);
  c.lead_max_age = 10;
  c.law = law;
  c.rate_source = rs;
  c.lead_source = ls;
  c.lf = kLf;
  const bool follower = ls == fc::LeadSource::Vehicle;
  c.ref_offset = {fx::Dist::from_raw(follower ? 6554 : 0), fx::Dist::from_raw(follower ? -6554 : 0)};
  c.lead_offset = c.ref_offset;
  c.luenberger = kLuenberger;
  c.passive = kPassive;
  c.rate_free = kRateFree;
  c.transform = kTransform;
  return c;
}

/// Initial estimator states: deliberately off (rate estimate 0.3 too high, filter and
/// beta at zero) so the estimators visibly converge during the run.
[[nodiscard]] constexpr fc::ControllerInit controller_init(fx::Pos x0, fx::Pos y0) noexcept {
  fc::ControllerInit i{};
  i.obs_p = {x0, y0};
  i.obs_v = {fx::Vel::from_raw(19661 + 32768), fx::Vel::from_raw(0)};
  i.filt_z = {x0, y0};
  i.beta = {fx::Q<16>::from_raw(0), fx::Q<16>::from_raw(0)};
  return i;
}

/// The follower's initial position (the run starts 0.2 behind and 0.15 left of its slot).
inline constexpr fx::Pos kFollowerX0 = fx::Pos::from_raw(-(std::int64_t{3} << 32) / 10);
inline constexpr fx::Pos kFollowerY0 = fx::Pos::from_raw((std::int64_t{1} << 32) / 4);

// ------------------------------------------------------------------ fixtures of the stateful ops

struct ObserverOut {
  fx::Pos p;
  fx::Vel v;
  fc::Hi32 v_hi;
};
struct PassiveOut {
  fx::Vel v;
  fx::Pos z;
};
struct RateFreeOut {
  fx::Accel u;
  fc::Hi32 beta;
};

struct Fixtures {
  static inline fc::LuenbergerObserver observer{};
  static inline fc::PassiveFilter passive{};
  static inline fc::RateFreeLaw rate_free{};
  static inline fc::FlatnessTransform transform{kTransform};
  static inline fc::VehicleController vc{};

  static void reset_observer() noexcept { observer.reset(kFollowerX0, fx::Vel::from_raw(32768)); }
  static ObserverOut step_observer(fx::Pos y, fx::Accel u) noexcept {
    const ObserverOut before{observer.position(), observer.rate(), observer.rate_hi()};
    observer.update(kLuenberger, y, u);
    return ObserverOut{observer.position(), before.v, observer.rate_hi()};
  }
  static void reset_passive() noexcept { passive.reset(kFollowerX0); }
  static PassiveOut step_passive(fx::Pos x, fx::Accel a_r) noexcept {
    const fx::Vel v = passive.step(kPassive, x, a_r);
    return PassiveOut{v, passive.state()};
  }
  static void reset_rate_free() noexcept { rate_free.reset(fx::Q<16>::from_raw(0)); }
  static RateFreeOut step_rate_free(fx::Dist D, fc::RefAxisSample ref, fx::Pos x) noexcept {
    const fx::Accel u = rate_free.step(kRateFree, D, ref, x);
    return RateFreeOut{u, rate_free.beta()};
  }
  static void reset_transform() noexcept { transform.reset(); }
  static fc::TransformResult step_transform(fx::Accel u, fx::Accel w, fx::Vel vx, fx::Vel vy) noexcept {
    return transform.step(u, w, vx, vy);
  }
  template <fc::Law L, fc::RateSource R>
  static void reset_vc() noexcept {
    static_cast<void>(vc.configure(controller_config(L, R, fc::LeadSource::Vehicle),
                                   controller_init(kFollowerX0, kFollowerY0)));
  }
  static fc::ControllerOutput step_vc(fc::ControllerInput in) noexcept { return vc.step(in); }
};

}  // namespace golden::control

template <>
struct golden::Codec<golden::control::ObserverOut>
    : golden::Fields<&golden::control::ObserverOut::p, &golden::control::ObserverOut::v,
                     &golden::control::ObserverOut::v_hi> {};
template <>
struct golden::Codec<golden::control::PassiveOut>
    : golden::Fields<&golden::control::PassiveOut::v, &golden::control::PassiveOut::z> {};
template <>
struct golden::Codec<golden::control::RateFreeOut>
    : golden::Fields<&golden::control::RateFreeOut::u, &golden::control::RateFreeOut::beta> {};

namespace golden {

// clang-format off
inline constexpr PureOp kControlPure[] = {
    pure<+[](fc::RefAxisSample ref, fx::Dist D, fx::Dist d, fc::AxisState self, fc::AxisState lead, fc::LfGains g) noexcept {
           return fc::LeaderFollowerLaw{g}.step(ref, D, d, self, lead); },
         Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kMag, Dom::kMag, Dom::kMag,
         Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kAny, Dom::kSmall, Dom::kMag,
         Dom::kMag, Dom::kMag, Dom::kMag, Dom::kMag>("LeaderFollowerLaw::step"),
    pure<+[](fc::RefAxisSample ref, fx::Dist D, fx::Dist d, fc::AxisState self, fc::AxisState lead) noexcept {
           return fc::LeaderFollowerLaw{control::kLf}.step(ref, D, d, self, lead); },
         Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kMag, Dom::kMag, Dom::kMag,
         Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kAny, Dom::kSmall, Dom::kMag>("LeaderFollowerLaw::step case 4 gains"),
    // reference_axis: fraction bits mapped into [32, 120], mantissas into |m| < 2^62 (its contract).
    pure<+[](fx::Pos x0, std::int64_t v, std::int64_t a, std::uint32_t fracs, std::uint32_t n) noexcept {
           fc::RefAxisConfig c{x0, (v >> 2), (a >> 2), static_cast<std::int8_t>(32U + (fracs & 0xFFU) % 89U),
                               static_cast<std::int8_t>(32U + ((fracs >> 8) & 0xFFU) % 89U)};
           return fc::reference_axis(c, 100, n); },
         Dom::kAny, Dom::kSmall, Dom::kAny, Dom::kAny, Dom::kAny, Dom::kAny, Dom::kAny, Dom::kPos>("reference_axis"),
    pure<+[](std::uint32_t n) noexcept { return fc::reference_axis(control::kReference.axis[0], 100, n); },
         Dom::kPos>("reference_axis paper x"),
    pure<+[](std::uint64_t X) noexcept { return fc::inv_sqrt_q32(X == 0 ? 1 : X); }, Dom::kAny, Dom::kPos>("inv_sqrt_q32"),
    pure<+[](fc::AxisState s, fx::Accel a, std::uint32_t age, fx::Coef period) noexcept {
           return fc::VehicleController::extrapolate(s, a, age & 0xFFU, period); },
         Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kMag, Dom::kPos, Dom::kPos>("VehicleController::extrapolate"),
};

inline constexpr SeqOp kControlSeq[] = {
    seq<&control::Fixtures::step_observer, &control::Fixtures::reset_observer,
        Dom::kAny, Dom::kSmall, Dom::kMag>("LuenbergerObserver::update"),
    seq<&control::Fixtures::step_passive, &control::Fixtures::reset_passive,
        Dom::kAny, Dom::kSmall, Dom::kMag>("PassiveFilter::step"),
    seq<&control::Fixtures::step_rate_free, &control::Fixtures::reset_rate_free,
        Dom::kSmall, Dom::kAny, Dom::kSmall, Dom::kMag, Dom::kMag, Dom::kAny, Dom::kSmall>("RateFreeLaw::step"),
    seq<&control::Fixtures::step_transform, &control::Fixtures::reset_transform,
        Dom::kMag, Dom::kMag, Dom::kMag, Dom::kMag>("FlatnessTransform::step"),
    seq_all<&control::Fixtures::step_vc, &control::Fixtures::reset_vc<fc::Law::LeaderFollower, fc::RateSource::Measured>,
            Dom::kMag>("VehicleController lf/measured closed loop"),
    seq_all<&control::Fixtures::step_vc, &control::Fixtures::reset_vc<fc::Law::LeaderFollower, fc::RateSource::Luenberger>,
            Dom::kMag>("VehicleController lf/luenberger closed loop"),
    seq_all<&control::Fixtures::step_vc, &control::Fixtures::reset_vc<fc::Law::RateFree, fc::RateSource::PassiveFilter>,
            Dom::kMag>("VehicleController ratefree/passive closed loop"),
};
// clang-format on

inline constexpr Group kControlGroup{"control", kControlPure, sizeof(kControlPure) / sizeof(kControlPure[0]),
                                     kControlSeq, sizeof(kControlSeq) / sizeof(kControlSeq[0])};

}  // namespace golden
