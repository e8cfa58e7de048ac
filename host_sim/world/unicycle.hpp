// The vehicle plant of Eq. (1) with speed as a state (dynamic extension):
//   x' = v cos psi,  y' = v sin psi,  psi' = omega,  v' = vdot
// inputs (vdot, omega) are held constant over a control period (zero-order hold) and
// integrated with classical RK4 in double precision over `substeps` sub-intervals.
#pragma once

#include <cmath>

namespace sim {

struct UnicycleState {
  double x{0}, y{0}, psi{0}, v{0};
};

struct UnicycleInput {
  double vdot{0}, omega{0};
};

/// Time derivative of the state for a held input.
inline UnicycleState unicycle_rate(const UnicycleState& s, const UnicycleInput& u) {
  return {s.v * std::cos(s.psi), s.v * std::sin(s.psi), u.omega, u.vdot};
}

/// Advance by dt with RK4 over `substeps` equal sub-intervals (substeps >= 1).
inline UnicycleState unicycle_step(UnicycleState s, const UnicycleInput& u, double dt, int substeps = 4) {
  const double h = dt / substeps;
  auto axpy = [](const UnicycleState& a, double k, const UnicycleState& b) {
    return UnicycleState{a.x + k * b.x, a.y + k * b.y, a.psi + k * b.psi, a.v + k * b.v};
  };
  for (int i = 0; i < substeps; ++i) {
    const UnicycleState k1 = unicycle_rate(s, u);
    const UnicycleState k2 = unicycle_rate(axpy(s, h / 2, k1), u);
    const UnicycleState k3 = unicycle_rate(axpy(s, h / 2, k2), u);
    const UnicycleState k4 = unicycle_rate(axpy(s, h, k3), u);
    s = UnicycleState{s.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
                      s.y + h / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
                      s.psi + h / 6 * (k1.psi + 2 * k2.psi + 2 * k3.psi + k4.psi),
                      s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
  }
  return s;
}

}  // namespace sim
