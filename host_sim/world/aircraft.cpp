// Six-degree-of-freedom aircraft: see aircraft.hpp and docs/uav.md.
#include "world/aircraft.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sim {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kMinVa = 0.1;  // m/s: below, the rate terms c/(2 Va) are taken at this speed
}  // namespace

Eigen::Matrix3d rotation(const Eigen::Vector4d& q) {
  const double e0 = q(0), e1 = q(1), e2 = q(2), e3 = q(3);
  Eigen::Matrix3d R;
  R << e1 * e1 + e0 * e0 - e2 * e2 - e3 * e3, 2 * (e1 * e2 - e3 * e0), 2 * (e1 * e3 + e2 * e0),
      2 * (e1 * e2 + e3 * e0), e2 * e2 + e0 * e0 - e1 * e1 - e3 * e3, 2 * (e2 * e3 - e1 * e0),
      2 * (e1 * e3 - e2 * e0), 2 * (e2 * e3 + e1 * e0), e3 * e3 + e0 * e0 - e1 * e1 - e2 * e2;
  return R;
}

Eigen::Vector4d euler_to_quaternion(double phi, double theta, double psi) {
  const double cp = std::cos(phi / 2), sp = std::sin(phi / 2);
  const double ct = std::cos(theta / 2), st = std::sin(theta / 2);
  const double cs = std::cos(psi / 2), ss = std::sin(psi / 2);
  return {cs * ct * cp + ss * st * sp, cs * ct * sp - ss * st * cp, cs * st * cp + ss * ct * sp,
          ss * ct * cp - cs * st * sp};
}

Eigen::Vector3d quaternion_to_euler(const Eigen::Vector4d& q) {
  const double e0 = q(0), e1 = q(1), e2 = q(2), e3 = q(3);
  const double phi = std::atan2(2 * (e0 * e1 + e2 * e3), e0 * e0 + e3 * e3 - e1 * e1 - e2 * e2);
  const double theta = std::asin(std::clamp(2 * (e0 * e2 - e1 * e3), -1.0, 1.0));
  const double psi = std::atan2(2 * (e0 * e3 + e1 * e2), e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3);
  return {phi, theta, psi};
}

void propeller(const AircraftParams& p, double Va, double dt, double& thrust, double& torque) {
  const double D = p.D_prop;
  const double V_in = p.V_max * dt;
  const double a = p.rho * std::pow(D, 5) * p.C_Q0 / (4 * kPi * kPi);
  const double b = p.rho * std::pow(D, 4) * p.C_Q1 * Va / (2 * kPi) + p.KQ * p.KV / p.R_motor;
  const double c = p.rho * std::pow(D, 3) * p.C_Q2 * Va * Va - p.KQ * V_in / p.R_motor + p.KQ * p.i0;
  const double disc = std::max(b * b - 4 * a * c, 0.0);
  const double omega = (-b + std::sqrt(disc)) / (2 * a);  // rad/s
  if (!(omega > 1e-9)) {
    thrust = 0;
    torque = 0;
    return;
  }
  const double J = 2 * kPi * Va / (omega * D);
  const double CT = p.C_T2 * J * J + p.C_T1 * J + p.C_T0;
  const double CQ = p.C_Q2 * J * J + p.C_Q1 * J + p.C_Q0;
  const double n = omega / (2 * kPi);
  thrust = p.rho * n * n * std::pow(D, 4) * CT;
  torque = p.rho * n * n * std::pow(D, 5) * CQ;
}

AirData air_data(const AircraftState& x, const Eigen::Vector3d& wind_ned) {
  const Eigen::Vector4d q = x.segment<4>(kE0).normalized();
  const Eigen::Vector3d vr = x.segment<3>(kU) - rotation(q).transpose() * wind_ned;
  AirData a;
  a.Va = vr.norm();
  a.alpha = std::atan2(vr(2), vr(0));
  a.beta = a.Va > 1e-12 ? std::asin(std::clamp(vr(1) / a.Va, -1.0, 1.0)) : 0.0;
  return a;
}

ForcesMoments forces_moments(const AircraftParams& p, const AircraftState& x, const Controls& u,
                             const Eigen::Vector3d& wind_ned) {
  ForcesMoments fm;
  const Eigen::Vector4d q = x.segment<4>(kE0).normalized();
  const double e0 = q(0), e1 = q(1), e2 = q(2), e3 = q(3);
  const double mg = p.mass * p.gravity;
  const Eigen::Vector3d fg{mg * 2 * (e1 * e3 - e2 * e0), mg * 2 * (e2 * e3 + e1 * e0),
                           mg * (e3 * e3 + e0 * e0 - e1 * e1 - e2 * e2)};
  const AirData air = air_data(x, wind_ned);
  fm.air = air;
  const double Va = air.Va, alpha = air.alpha, beta = air.beta;
  const double Vr = std::max(Va, kMinVa);
  const double pr = x(kP), qr = x(kQ), rr = x(kR);
  const double qS = 0.5 * p.rho * Va * Va * p.S_wing;

  // stall blend
  const double em = std::exp(-p.M * (alpha - p.alpha0)), ep = std::exp(p.M * (alpha + p.alpha0));
  const double sigma = (1 + em + ep) / ((1 + em) * (1 + ep));
  const double CL_lin = p.C_L_0 + p.C_L_alpha * alpha;
  const double sgn = alpha >= 0 ? 1.0 : -1.0;
  const double CL = (1 - sigma) * CL_lin + sigma * 2 * sgn * std::sin(alpha) * std::sin(alpha) * std::cos(alpha);
  const double CD = p.C_D_p + CL_lin * CL_lin / (kPi * p.e * p.AR());

  const double lift = qS * (CL + p.C_L_q * p.c / (2 * Vr) * qr + p.C_L_delta_e * u.de);
  const double drag = qS * (CD + p.C_D_q * p.c / (2 * Vr) * qr + p.C_D_delta_e * u.de);

  double T = 0, Qp = 0;
  propeller(p, Va, u.dt, T, Qp);
  fm.thrust = T;
  fm.prop_torque = Qp;

  const double ca = std::cos(alpha), sa = std::sin(alpha);
  const double bb = p.b / (2 * Vr);
  fm.force(0) = fg(0) + T - ca * drag + sa * lift;
  fm.force(2) = fg(2) - sa * drag - ca * lift;
  fm.force(1) = fg(1) + qS * (p.C_Y_0 + p.C_Y_beta * beta + p.C_Y_p * bb * pr + p.C_Y_r * bb * rr +
                              p.C_Y_delta_a * u.da + p.C_Y_delta_r * u.dr);
  fm.moment(0) = qS * p.b *
                     (p.C_ell_0 + p.C_ell_beta * beta + p.C_ell_p * bb * pr + p.C_ell_r * bb * rr +
                      p.C_ell_delta_a * u.da + p.C_ell_delta_r * u.dr) -
                 Qp;
  fm.moment(1) = qS * p.c * (p.C_m_0 + p.C_m_alpha * alpha + p.C_m_q * p.c / (2 * Vr) * qr + p.C_m_delta_e * u.de);
  fm.moment(2) = qS * p.b *
                 (p.C_n_0 + p.C_n_beta * beta + p.C_n_p * bb * pr + p.C_n_r * bb * rr + p.C_n_delta_a * u.da +
                  p.C_n_delta_r * u.dr);
  return fm;
}

AircraftState aircraft_derivative(const AircraftParams& p, const AircraftState& x, const Controls& u,
                                  const Eigen::Vector3d& wind_ned) {
  const ForcesMoments fm = forces_moments(p, x, u, wind_ned);
  const InertiaGammas G = inertia_gammas(p);
  const Eigen::Vector4d qn = x.segment<4>(kE0).normalized();
  const double uu = x(kU), vv = x(kV), ww = x(kW);
  const double e0 = x(kE0), e1 = x(kE1), e2 = x(kE2), e3 = x(kE3);
  const double pp = x(kP), qq = x(kQ), rr = x(kR);
  const double l = fm.moment(0), m = fm.moment(1), n = fm.moment(2);
  AircraftState d;
  d.segment<3>(kPn) = rotation(qn) * Eigen::Vector3d{uu, vv, ww};
  d(kU) = rr * vv - qq * ww + fm.force(0) / p.mass;
  d(kV) = pp * ww - rr * uu + fm.force(1) / p.mass;
  d(kW) = qq * uu - pp * vv + fm.force(2) / p.mass;
  d(kE0) = 0.5 * (-pp * e1 - qq * e2 - rr * e3);
  d(kE1) = 0.5 * (pp * e0 + rr * e2 - qq * e3);
  d(kE2) = 0.5 * (qq * e0 - rr * e1 + pp * e3);
  d(kE3) = 0.5 * (rr * e0 + qq * e1 - pp * e2);
  d(kP) = G.g[1] * pp * qq - G.g[2] * qq * rr + G.g[3] * l + G.g[4] * n;
  d(kQ) = G.g[5] * pp * rr - G.g[6] * (pp * pp - rr * rr) + m / p.Jy;
  d(kR) = G.g[7] * pp * qq - G.g[1] * qq * rr + G.g[4] * l + G.g[8] * n;
  return d;
}

AircraftState aircraft_step(const AircraftParams& p, AircraftState x, const Controls& u, double dt, int substeps,
                            const Eigen::Vector3d& wind_ned) {
  const double h = dt / std::max(substeps, 1);
  for (int i = 0; i < std::max(substeps, 1); ++i) {
    const AircraftState k1 = aircraft_derivative(p, x, u, wind_ned);
    const AircraftState k2 = aircraft_derivative(p, x + h / 2 * k1, u, wind_ned);
    const AircraftState k3 = aircraft_derivative(p, x + h / 2 * k2, u, wind_ned);
    const AircraftState k4 = aircraft_derivative(p, x + h * k3, u, wind_ned);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    x.segment<4>(kE0).normalize();
  }
  return x;
}

AircraftState from_euler(const EulerState& xe) {
  AircraftState x;
  x.segment<6>(kPn) = xe.segment<6>(ePn);
  x.segment<4>(kE0) = euler_to_quaternion(xe(ePhi), xe(eTheta), xe(ePsi));
  x.segment<3>(kP) = xe.segment<3>(eP);
  return x;
}

EulerState to_euler(const AircraftState& x) {
  EulerState xe;
  xe.segment<6>(ePn) = x.segment<6>(kPn);
  xe.segment<3>(ePhi) = quaternion_to_euler(x.segment<4>(kE0).normalized());
  xe.segment<3>(eP) = x.segment<3>(kP);
  return xe;
}

EulerState euler_derivative(const AircraftParams& p, const EulerState& xe, const Controls& u,
                            const Eigen::Vector3d& wind_ned) {
  const AircraftState d = aircraft_derivative(p, from_euler(xe), u, wind_ned);
  const double phi = xe(ePhi), th = xe(eTheta);
  const double pp = xe(eP), qq = xe(eQ), rr = xe(eR);
  EulerState de;
  de.segment<6>(ePn) = d.segment<6>(kPn);
  de(ePhi) = pp + std::sin(phi) * std::tan(th) * qq + std::cos(phi) * std::tan(th) * rr;
  de(eTheta) = std::cos(phi) * qq - std::sin(phi) * rr;
  de(ePsi) = (std::sin(phi) * qq + std::cos(phi) * rr) / std::cos(th);
  de.segment<3>(eP) = d.segment<3>(kP);
  return de;
}

}  // namespace sim
