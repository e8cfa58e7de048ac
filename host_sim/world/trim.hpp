// Trim and numerical linearisation of the six-degree-of-freedom aircraft (aircraft.hpp),
// computed on the host from the parameters (docs/uav.md, "Trim" and "Linear model"),
// and the linear perturbation plant (the paper's own plant, Sec. VI.B).
#pragma once

#include <Eigen/Dense>

#include "world/aircraft.hpp"

namespace sim {

/// Steady flight at airspeed Va and flight-path angle gamma, wings level, no turn, no
/// sideslip (v = 0, phi = psi = 0, p = q = r = 0), heading north at altitude h.
struct Trim {
  double Va{25}, gamma{0}, h{100};
  double alpha{0};
  AircraftState x{AircraftState::Zero()};
  Controls u{};
  AircraftState xdot{AircraftState::Zero()};  ///< the derivative at the trim (residuals)
  int iterations{0};
};

/// Newton solve of u_dot = w_dot = p_dot = q_dot = r_dot = 0 for (alpha, de, dt, da, dr)
/// with theta = alpha + gamma. v_dot is not zeroed: with beta = phi = 0 the side force of
/// da and dr is left over (1.6e-3 m/s^2 for the Aerosonde; docs/uav.md). Throws
/// std::runtime_error if Newton does not converge.
Trim compute_trim(const AircraftParams& p, double Va, double gamma = 0, double h = 100);

/// Jacobians of the Euler form (euler_derivative) at (xe, u), by central differences
/// with step `eps` (absolute, per state and input). State order of EulerState, inputs
/// [de da dr dt].
struct Linearisation {
  Eigen::Matrix<double, 12, 12> A;
  Eigen::Matrix<double, 12, 4> B;
};
Linearisation linearise(const AircraftParams& p, const EulerState& xe, const Controls& u, double eps = 1e-6);

/// The book's split models (the published [linear_model] layout):
/// x_lon = [u, w, q, theta, h], u_lon = [de, dt]; x_lat = [v, p, r, phi, psi], u_lat = [da, dr].
struct SplitModels {
  Eigen::Matrix<double, 5, 5> A_lon, A_lat;
  Eigen::Matrix<double, 5, 2> B_lon, B_lat;
};
SplitModels split_models(const Linearisation& lin);

/// The autopilot's design model, perturbations about trim:
/// x = [u v w p q r phi theta psi h] (10), inputs [de da dr dt] (4).
/// Positions north/east are left out (docs/uav.md: they have no equilibrium for psi != 0).
inline constexpr int kDesignStates = 10;
enum DesignIndex : int { dU = 0, dV, dW, dP, dQ, dR, dPhi, dTheta, dPsi, dH };
struct DesignModel {
  Eigen::Matrix<double, 10, 10> A;
  Eigen::Matrix<double, 10, 4> B;
};
DesignModel design_model(const Linearisation& lin);

/// The design-model perturbation of a full state about a trim (psi taken as is: the
/// trim heading is 0; psi wrapped to (-pi, pi]).
Eigen::Matrix<double, 10, 1> design_perturbation(const Trim& trim, const AircraftState& x);

/// Linear perturbation plant: the design model's states integrate x' = A x + B du (RK4,
/// du held), the north/east position with the exact kinematics of the total body
/// velocity and attitude (trim + perturbation), so that heading changes move the
/// aircraft where they would (docs/uav.md, "Linear plant").
class LinearAircraft {
 public:
  LinearAircraft(const Trim& trim, const DesignModel& m) : trim_(trim), m_(m) {}
  /// Start from a full state (converted to a perturbation about the trim).
  void reset(const AircraftState& x);
  /// Advance by dt with the total controls u (the trim controls are subtracted).
  void step(const Controls& u, double dt, int substeps = 1);
  /// The full state equivalent (trim + perturbation; quaternion from the Euler angles).
  [[nodiscard]] AircraftState state() const;
  [[nodiscard]] const Eigen::Matrix<double, 10, 1>& perturbation() const { return dx_; }

 private:
  Trim trim_;
  DesignModel m_;
  Eigen::Matrix<double, 10, 1> dx_{Eigen::Matrix<double, 10, 1>::Zero()};
  double pn_{0}, pe_{0};
};

}  // namespace sim
