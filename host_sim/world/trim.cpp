// Trim, linearisation and the linear plant: see trim.hpp and docs/uav.md.
#include "world/trim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sim {

namespace {

AircraftState trim_state(double Va, double gamma, double h, double alpha) {
  EulerState xe = EulerState::Zero();
  xe(ePd) = -h;
  xe(eU) = Va * std::cos(alpha);
  xe(eW) = Va * std::sin(alpha);
  xe(eTheta) = alpha + gamma;
  return from_euler(xe);
}

Eigen::Matrix<double, 5, 1> trim_residual(const AircraftParams& p, double Va, double gamma, double h,
                                          const Eigen::Matrix<double, 5, 1>& z) {
  const AircraftState x = trim_state(Va, gamma, h, z(0));
  const AircraftState d = aircraft_derivative(p, x, Controls{z(1), z(3), z(4), z(2)});
  return {d(kU), d(kW), d(kP), d(kQ), d(kR)};
}

double wrap_pi(double a) {
  a = std::remainder(a, 2 * std::numbers::pi);
  return a;
}

}  // namespace

Trim compute_trim(const AircraftParams& p, double Va, double gamma, double h) {
  // z = [alpha, de, dt, da, dr]
  Eigen::Matrix<double, 5, 1> z{0.05, -0.1, 0.5, 0.0, 0.0};
  Trim t;
  t.Va = Va;
  t.gamma = gamma;
  t.h = h;
  int it = 0;
  for (; it < 50; ++it) {
    const Eigen::Matrix<double, 5, 1> r = trim_residual(p, Va, gamma, h, z);
    if (r.cwiseAbs().maxCoeff() < 1e-12) break;
    Eigen::Matrix<double, 5, 5> J;
    for (int j = 0; j < 5; ++j) {
      Eigen::Matrix<double, 5, 1> zp = z, zm = z;
      const double e = 1e-7;
      zp(j) += e;
      zm(j) -= e;
      J.col(j) = (trim_residual(p, Va, gamma, h, zp) - trim_residual(p, Va, gamma, h, zm)) / (2 * e);
    }
    z -= J.fullPivLu().solve(r);
  }
  const Eigen::Matrix<double, 5, 1> r = trim_residual(p, Va, gamma, h, z);
  if (!(r.cwiseAbs().maxCoeff() < 1e-9)) throw std::runtime_error("compute_trim: Newton did not converge");
  t.alpha = z(0);
  t.x = trim_state(Va, gamma, h, z(0));
  t.u = Controls{z(1), z(3), z(4), z(2)};
  t.xdot = aircraft_derivative(p, t.x, t.u);
  t.iterations = it;
  return t;
}

Linearisation linearise(const AircraftParams& p, const EulerState& xe, const Controls& u, double eps) {
  Linearisation L;
  for (int j = 0; j < 12; ++j) {
    EulerState xp = xe, xm = xe;
    xp(j) += eps;
    xm(j) -= eps;
    L.A.col(j) = (euler_derivative(p, xp, u) - euler_derivative(p, xm, u)) / (2 * eps);
  }
  const Eigen::Vector4d u0 = u.vec();
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d up = u0, um = u0;
    up(j) += eps;
    um(j) -= eps;
    L.B.col(j) = (euler_derivative(p, xe, Controls::from(up)) - euler_derivative(p, xe, Controls::from(um))) / (2 * eps);
  }
  return L;
}

SplitModels split_models(const Linearisation& lin) {
  // h = -pd: its row and column change sign.
  const int lon[5] = {eU, eW, eQ, eTheta, ePd};
  const int lat[5] = {eV, eP, eR, ePhi, ePsi};
  const double slon[5] = {1, 1, 1, 1, -1};
  SplitModels s;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      s.A_lon(i, j) = slon[i] * slon[j] * lin.A(lon[i], lon[j]);
      s.A_lat(i, j) = lin.A(lat[i], lat[j]);
    }
    s.B_lon(i, 0) = slon[i] * lin.B(lon[i], 0);
    s.B_lon(i, 1) = slon[i] * lin.B(lon[i], 3);
    s.B_lat(i, 0) = lin.B(lat[i], 1);
    s.B_lat(i, 1) = lin.B(lat[i], 2);
  }
  return s;
}

DesignModel design_model(const Linearisation& lin) {
  const int idx[10] = {eU, eV, eW, eP, eQ, eR, ePhi, eTheta, ePsi, ePd};
  const double sg[10] = {1, 1, 1, 1, 1, 1, 1, 1, 1, -1};
  DesignModel m;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) m.A(i, j) = sg[i] * sg[j] * lin.A(idx[i], idx[j]);
    for (int j = 0; j < 4; ++j) m.B(i, j) = sg[i] * lin.B(idx[i], j);
  }
  return m;
}

Eigen::Matrix<double, 10, 1> design_perturbation(const Trim& trim, const AircraftState& x) {
  const EulerState xe = to_euler(x), te = to_euler(trim.x);
  Eigen::Matrix<double, 10, 1> d;
  d(dU) = xe(eU) - te(eU);
  d(dV) = xe(eV) - te(eV);
  d(dW) = xe(eW) - te(eW);
  d(dP) = xe(eP) - te(eP);
  d(dQ) = xe(eQ) - te(eQ);
  d(dR) = xe(eR) - te(eR);
  d(dPhi) = xe(ePhi) - te(ePhi);
  d(dTheta) = xe(eTheta) - te(eTheta);
  d(dPsi) = wrap_pi(xe(ePsi));
  d(dH) = -xe(ePd) - trim.h;
  return d;
}

void LinearAircraft::reset(const AircraftState& x) {
  dx_ = design_perturbation(trim_, x);
  pn_ = x(kPn);
  pe_ = x(kPe);
}

AircraftState LinearAircraft::state() const {
  const EulerState te = to_euler(trim_.x);
  EulerState xe = te;
  xe(ePn) = pn_;
  xe(ePe) = pe_;
  xe(ePd) = -(trim_.h + dx_(dH));
  xe(eU) += dx_(dU);
  xe(eV) += dx_(dV);
  xe(eW) += dx_(dW);
  xe(eP) += dx_(dP);
  xe(eQ) += dx_(dQ);
  xe(eR) += dx_(dR);
  xe(ePhi) += dx_(dPhi);
  xe(eTheta) += dx_(dTheta);
  xe(ePsi) = dx_(dPsi);
  return from_euler(xe);
}

void LinearAircraft::step(const Controls& u, double dt, int substeps) {
  const Eigen::Vector4d du = u.vec() - trim_.u.vec();
  const int n = std::max(substeps, 1);
  const double h = dt / n;
  using V12 = Eigen::Matrix<double, 12, 1>;
  // [dx (10), pn, pe]
  auto f = [&](const V12& s) {
    V12 d;
    d.head<10>() = m_.A * s.head<10>() + m_.B * du;
    const EulerState te = to_euler(trim_.x);
    const Eigen::Vector3d vb{te(eU) + s(dU), s(dV), te(eW) + s(dW)};
    const Eigen::Matrix3d R = rotation(euler_to_quaternion(s(dPhi), te(eTheta) + s(dTheta), s(dPsi)));
    const Eigen::Vector3d vn = R * vb;
    d(10) = vn(0);
    d(11) = vn(1);
    return d;
  };
  V12 s;
  s.head<10>() = dx_;
  s(10) = pn_;
  s(11) = pe_;
  for (int i = 0; i < n; ++i) {
    const V12 k1 = f(s), k2 = f(s + h / 2 * k1), k3 = f(s + h / 2 * k2), k4 = f(s + h * k3);
    s += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  dx_ = s.head<10>();
  dx_(dPsi) = wrap_pi(dx_(dPsi));
  pn_ = s(10);
  pe_ = s(11);
}

}  // namespace sim
