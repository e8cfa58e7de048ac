// Host-only drivers of the golden sequence ops: the closed-loop run along which the
// VehicleController sets are recorded. A follower (the op's own controller instance,
// configured by the op's reset) tracks a lead vehicle one slot ahead; the lead runs its
// own host-side controller on the reference (the formation lead). Both vehicles are
// RK4 unicycles (host_sim/world/unicycle.hpp) in double precision, measured exactly
// (rounded to the fixed formats); the lead's deviation reaches the follower one period
// late (extrapolated by one period), and is lost for ticks 120..129 (zero deviation).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "control/reference.hpp"
#include "control/slot.hpp"
#include "control/vehicle_controller.hpp"
#include "fixed/host_convert.hpp"
#include "golden/golden.hpp"
#include "golden/ops_control.hpp"
#include "golden_inputs.hpp"
#include "world/unicycle.hpp"
#if defined(GOLDEN_HAS_AUTOPILOT)
#include "golden/ops_autopilot.hpp"
#include "world/aircraft.hpp"
#include "world/trim.hpp"
#endif

namespace golden::gen {

struct ClosedLoop {
  static constexpr double kDt = 0.01;
  static inline sim::UnicycleState follower{};
  static inline sim::UnicycleState lead{};
  static inline fc::VehicleController lead_vc{};
  static inline fc::SlotTrajectory lead_slot{}, follower_slot{};
  static inline fc::Deviation lead_broadcast{};

  static fc::ControllerInput measure(std::uint32_t tick, fc::SlotTrajectory& slot, const sim::UnicycleState& s) {
    fc::ControllerInput in{};
    in.tick = tick;
    in.slot = slot.sample(tick);
    in.x = fx::host::to_pos(s.x);
    in.y = fx::host::to_pos(s.y);
    in.vx = fx::host::to_q<16>(s.v * std::cos(s.psi));
    in.vy = fx::host::to_q<16>(s.v * std::sin(s.psi));
    return in;
  }
  static sim::UnicycleInput command(const fc::ControllerOutput& o) {
    return sim::UnicycleInput{fx::host::to_double(o.v_dot), fx::host::to_double(o.omega)};
  }

  static bool drive(std::uint32_t k, const Word* prev_out, Word* in, std::mt19937_64& /*rng*/) {
    if (k == 0) {
      follower = sim::UnicycleState{fx::host::to_double(control::kFollowerX0), fx::host::to_double(control::kFollowerY0),
                                    0.2, 0.3};
      lead = sim::UnicycleState{0.05, -0.02, 0.0, 0.5};
      const auto lcfg = control::controller_config(fc::Law::LeaderFollower, fc::RateSource::Measured, false);
      const auto fcfg = control::controller_config(fc::Law::LeaderFollower, fc::RateSource::Measured, true);
      if (lead_slot.configure(control::kReference, lcfg.ref_offset) != fc::ReferenceError::Ok) return false;
      if (follower_slot.configure(control::kReference, fcfg.ref_offset) != fc::ReferenceError::Ok) return false;
      if (lead_vc.configure(lcfg, control::controller_init()) != fc::ConfigError::Ok) return false;
      lead_broadcast = fc::Deviation{};
    } else {
      // The follower applies the command the op computed for the previous tick.
      const fc::ControllerOutput prev = Codec<fc::ControllerOutput>::get(prev_out);
      if ((prev.flags & fc::kUnconfigured) != 0) return false;
      follower = sim::unicycle_step(follower, command(prev), kDt);
    }
    // The lead: measure, control, broadcast (received by the follower next tick, brought
    // to the follower's tick as the node does), move. Lost for ticks 120..129: the
    // follower then tracks the lead's ideal slot (a zero deviation).
    const fc::ControllerOutput lead_out = lead_vc.step(measure(k, lead_slot, lead));
    fc::ControllerInput fin = measure(k, follower_slot, follower);
    const bool valid = k > 0 && !(k >= 120 && k < 130);
    fin.lead = valid ? fc::extrapolate(lead_broadcast, 1, control::controller_config(fc::Law::LeaderFollower,
                                                                                      fc::RateSource::Measured, true)
                                                              .period)
                     : fc::Deviation{};
    lead_broadcast = lead_out.publish;
    lead = sim::unicycle_step(lead, command(lead_out), kDt);
    Codec<fc::ControllerInput>::put(in, fin);
    return true;
  }
};

#if defined(GOLDEN_HAS_AUTOPILOT)
/// The autopilot's recorded run: the nonlinear Aerosonde (RK4 at the autopilot period,
/// exact measurements rounded to the input formats) from trim at 25 m/s, commanded as
/// the formation law would: speed and turn-rate ramps of a few seconds each, with a
/// seeded random part, so the run turns, speeds up and slows down.
struct AircraftLoop {
  static inline sim::AircraftParams params{};
  static inline sim::AircraftState x{};
  static inline double vdot{0}, omega{0};

  static bool drive(std::uint32_t k, const Word* prev_out, Word* in, std::mt19937_64& rng) {
    const double dt = 1.0 / autopilot::kConfig.rate_hz;
    if (k == 0) {
      x = sim::compute_trim(params, 25.0, 0.0, 100.0).x;
    } else {
      const fa::AutopilotOutput o = Codec<fa::AutopilotOutput>::get(prev_out);
      if ((o.flags & fa::kApUnconfigured) != 0) return false;
      const sim::Controls u{fx::host::to_double(o.surface[0]), fx::host::to_double(o.surface[1]),
                            fx::host::to_double(o.surface[2]), fx::host::to_double(o.throttle)};
      x = sim::aircraft_step(params, x, u, dt);
    }
    if (k % 50 == 0) {  // a new formation command every 0.5 s
      std::uniform_real_distribution<double> a(-0.6, 0.6), w(-0.15, 0.15);
      vdot = a(rng);
      omega = w(rng);
    }
    const Eigen::Vector4d q = x.segment<4>(sim::kE0).normalized();
    const Eigen::Vector3d e = sim::quaternion_to_euler(q);
    const Eigen::Vector3d vn = sim::rotation(q) * x.segment<3>(sim::kU);
    fa::AutopilotInput i{};
    i.u = fx::host::to_q<16>(x(sim::kU));
    i.v = fx::host::to_q<16>(x(sim::kV));
    i.w = fx::host::to_q<16>(x(sim::kW));
    i.p = fx::host::to_q<24>(x(sim::kP));
    i.q = fx::host::to_q<24>(x(sim::kQ));
    i.r = fx::host::to_q<24>(x(sim::kR));
    i.phi = fx::host::to_q<29>(e(0));
    i.theta = fx::host::to_q<29>(e(1));
    i.psi = fx::host::to_q<29>(e(2));
    i.h = fx::host::to_q<16>(-x(sim::kPd));
    i.speed = fx::host::to_q<16>(std::hypot(vn(0), vn(1)));
    i.course = fx::host::to_q<29>(std::atan2(vn(1), vn(0)));
    i.v_dot = fx::host::to_q<16>(vdot);
    i.omega = fx::host::to_q<24>(omega);
    Codec<fa::AutopilotInput>::put(in, i);
    return true;
  }
};
#endif

/// Consecutive ticks 0, 1, 2, ... (ops that carry their own plant, e.g. the node chain).
inline bool tick_driver(std::uint32_t k, const Word*, Word* in, std::mt19937_64&) {
  in[0] = static_cast<Word>(k);
  return true;
}

/// The driver for a sequence op, or nullptr for random inputs from its domains.
inline Driver driver_for(const char* name) {
#if defined(GOLDEN_HAS_AUTOPILOT)
  if (std::strstr(name, "aircraft loop") != nullptr) return &AircraftLoop::drive;
#endif
  if (std::strstr(name, "closed loop") != nullptr) return &ClosedLoop::drive;
  if (std::strstr(name, "VehicleNode chain") != nullptr) return &tick_driver;
  return nullptr;
}

}  // namespace golden::gen
