// The world's sensor model (host only): what a vehicle's sensors report of its true
// state, with the scenario's Gaussian noise drawn from the vehicle's own stream in a
// fixed order (x, y, speed, heading). One definition for the world (sim::WorldCore,
// which turns it into SENSOR_POS / SENSOR_VEL frames) and for the double-precision model
// (sim::DiscreteModel), so both see the same draws.
#pragma once

#include "scenario/scenario.hpp"
#include "world/unicycle.hpp"

namespace sim {

struct SensedState {
  double x{0}, y{0}, v{0}, psi{0};
};

/// The sensed state of `st`; noise only when `noisy` (rng advanced by four draws then).
[[nodiscard]] inline SensedState sense(const UnicycleState& st, const scenario::Sensors& s, bool noisy,
                                       scenario::NormalRng& rng) {
  SensedState m{st.x, st.y, st.v, st.psi};
  if (noisy) {
    m.x += s.position_std * rng.normal();
    m.y += s.position_std * rng.normal();
    m.v += s.speed_std * rng.normal();
    m.psi += s.heading_std * rng.normal();
  }
  return m;
}

}  // namespace sim
