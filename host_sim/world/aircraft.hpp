// Six-degree-of-freedom aircraft (Beard & McLain, ch. 3-4 and McLain's propulsion
// addendum), the plant of the paper's UAV case (Sec. VI.B) beside the unicycle:
//  - AircraftState: 13 states [pn pe pd u v w e0 e1 e2 e3 p q r] (NED position, body
//    velocity, unit quaternion with e0 the scalar part, body rates);
//  - forces and moments: gravity, lift/drag with the stall blend sigma(alpha), side
//    force, roll/pitch/yaw moments, the motor + propeller quadratic (thrust and the
//    propeller torque, which is subtracted in roll), optional steady wind (NED);
//  - aircraft_step(): classical RK4 with the quaternion renormalised after each step;
//  - the 12-state Euler form [pn pe pd u v w phi theta psi p q r] for trim and
//    linearisation (trim.hpp).
// All double precision, host only (Eigen). Equations and sources: docs/uav.md.
#pragma once

#include <Eigen/Dense>

#include "world/aerosonde_params.hpp"

namespace sim {

using AircraftState = Eigen::Matrix<double, 13, 1>;
using EulerState = Eigen::Matrix<double, 12, 1>;

/// Indices into AircraftState.
enum AircraftIndex : int { kPn = 0, kPe, kPd, kU, kV, kW, kE0, kE1, kE2, kE3, kP, kQ, kR };
/// Indices into EulerState.
enum EulerIndex : int { ePn = 0, ePe, ePd, eU, eV, eW, ePhi, eTheta, ePsi, eP, eQ, eR };

/// Control inputs: surfaces in rad, throttle 0..1 (mavsim order).
struct Controls {
  double de{0}, da{0}, dr{0}, dt{0};
  [[nodiscard]] Eigen::Vector4d vec() const { return {de, da, dr, dt}; }
  static Controls from(const Eigen::Vector4d& v) { return {v(0), v(1), v(2), v(3)}; }
};

struct AirData {
  double Va{0}, alpha{0}, beta{0};
};

struct ForcesMoments {
  Eigen::Vector3d force{Eigen::Vector3d::Zero()};   ///< body axes, N
  Eigen::Vector3d moment{Eigen::Vector3d::Zero()};  ///< body axes (l, m, n), N m
  double thrust{0}, prop_torque{0};                  ///< propeller T_p (N), Q_p (N m)
  AirData air{};
};

/// Body -> NED rotation of a (normalised) quaternion.
Eigen::Matrix3d rotation(const Eigen::Vector4d& q);
/// 3-2-1 Euler angles <-> quaternion (e0 scalar).
Eigen::Vector4d euler_to_quaternion(double phi, double theta, double psi);
Eigen::Vector3d quaternion_to_euler(const Eigen::Vector4d& q);

/// Propeller thrust and torque at airspeed Va and throttle dt (McLain's addendum).
void propeller(const AircraftParams& p, double Va, double dt, double& thrust, double& torque);

/// Forces and moments in body axes; `wind_ned` is a steady wind (m/s, NED).
ForcesMoments forces_moments(const AircraftParams& p, const AircraftState& x, const Controls& u,
                             const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

/// dx/dt of the 13-state model.
AircraftState aircraft_derivative(const AircraftParams& p, const AircraftState& x, const Controls& u,
                                  const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

/// Advance by dt with RK4 over `substeps` sub-intervals, controls held; the quaternion
/// is renormalised after every sub-step.
AircraftState aircraft_step(const AircraftParams& p, AircraftState x, const Controls& u, double dt,
                            int substeps = 1, const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

/// Conversions between the quaternion and the Euler form.
AircraftState from_euler(const EulerState& xe);
EulerState to_euler(const AircraftState& x);

/// dx/dt of the 12-state Euler form (the same dynamics; attitude kinematics by the
/// Euler-angle rates). Used for trim and linearisation.
EulerState euler_derivative(const AircraftParams& p, const EulerState& xe, const Controls& u,
                            const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

/// Air data of a state (Va, alpha, beta) with a steady wind.
AirData air_data(const AircraftState& x, const Eigen::Vector3d& wind_ned = Eigen::Vector3d::Zero());

}  // namespace sim
