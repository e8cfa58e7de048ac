// Host design of the aircraft's inner loop: see autopilot_design.hpp and docs/uav.md.
#include "design/autopilot_design.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fixed/host_convert.hpp"

namespace design {

namespace {

Eigen::MatrixXd expm(const Eigen::MatrixXd& M) {
  // scaling and squaring with a Taylor series: ||M / 2^s|| <= 1/2, 20 terms (error
  // below 2^-20 / 20! relative, far under double rounding)
  const double norm = M.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  if (norm > 0.5) s = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Eigen::MatrixXd X = M / std::ldexp(1.0, s);
  Eigen::MatrixXd E = Eigen::MatrixXd::Identity(M.rows(), M.cols());
  Eigen::MatrixXd term = E;
  for (int k = 1; k <= 20; ++k) {
    term = term * X / k;
    E += term;
  }
  for (int i = 0; i < s; ++i) E = E * E;
  return E;
}

double wrap_pi(double a) { return std::remainder(a, 2 * std::numbers::pi); }

}  // namespace

void c2d_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T, Eigen::MatrixXd& Ad, Eigen::MatrixXd& Bd) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * T;
  M.topRightCorner(n, m) = B * T;
  const Eigen::MatrixXd E = expm(M);
  Ad = E.topLeftCorner(n, n);
  Bd = E.topRightCorner(n, m);
}

Eigen::MatrixXd dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R) {
  // Structured doubling (Chu, Fan, Lin 2005): A_{k+1} = A_k W^-1 A_k,
  // G_{k+1} = G_k + A_k W^-1 G_k A_k', H_{k+1} = H_k + A_k' H_k W^-1 A_k, W = I + G_k H_k;
  // H_k -> P quadratically.
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd Ak = A, Gk = B * R.ldlt().solve(B.transpose()), Hk = Q;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WA = W.solve(Ak), WG = W.solve(Gk);
    const Eigen::MatrixXd Hn = Hk + Ak.transpose() * Hk * WA;
    Gk = Gk + Ak * WG * Ak.transpose();
    Ak = Ak * WA;
    const double change = (Hn - Hk).cwiseAbs().maxCoeff();
    Hk = 0.5 * (Hn + Hn.transpose());
    if (change <= 1e-13 * std::max(1.0, Hk.cwiseAbs().maxCoeff())) return Hk;
  }
  throw std::runtime_error("dare: structured doubling did not converge");
}

double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd Res =
      Q + A.transpose() * P * A - A.transpose() * P * B * S.ldlt().solve(B.transpose() * P * A) - P;
  return Res.cwiseAbs().maxCoeff() / std::max(1.0, P.cwiseAbs().maxCoeff());
}

Eigen::VectorXcd AutopilotDesign::closed_loop_eigenvalues() const {
  Eigen::Matrix<double, 4, 14> K;
  K << Kx, Kxi;
  const Eigen::MatrixXd Acl = Aaug - Baug * K;
  return Eigen::EigenSolver<Eigen::MatrixXd>(Acl).eigenvalues();
}

AutopilotDesign design_autopilot(const sim::AircraftParams& p, double Va, double h, double rate_hz,
                                 const AutopilotWeights& w, const AutopilotLimits& lim) {
  if (!(rate_hz >= 1 && rate_hz <= 10000)) throw std::invalid_argument("design_autopilot: rate_hz in [1, 10000]");
  AutopilotDesign d;
  d.rate_hz = rate_hz;
  d.weights = w;
  d.limits = lim;
  d.trim = sim::compute_trim(p, Va, 0.0, h);
  d.model = sim::design_model(sim::linearise(p, sim::to_euler(d.trim.x), d.trim.u));
  const double T = 1.0 / rate_hz;

  d.C.setZero();
  d.C(yV, sim::dU) = d.trim.x(sim::kU) / Va;
  d.C(yV, sim::dW) = d.trim.x(sim::kW) / Va;
  d.C(yPsi, sim::dPsi) = 1;
  d.C(ySide, sim::dV) = 1;
  d.C(yH, sim::dH) = 1;

  Eigen::MatrixXd Ad, Bd;
  c2d_zoh(d.model.A, d.model.B, T, Ad, Bd);
  d.Ad = Ad;
  d.Bd = Bd;
  d.Aaug.setZero();
  d.Aaug.topLeftCorner<10, 10>() = d.Ad;
  d.Aaug.bottomLeftCorner<4, 10>() = T * d.C;
  d.Aaug.bottomRightCorner<4, 4>().setIdentity();
  d.Baug.setZero();
  d.Baug.topRows<10>() = d.Bd;
  d.Qaug.setZero();
  for (int i = 0; i < 10; ++i) d.Qaug(i, i) = w.q_x[static_cast<std::size_t>(i)];
  for (int i = 0; i < 4; ++i) d.Qaug(10 + i, 10 + i) = w.q_xi[static_cast<std::size_t>(i)];
  d.R.setZero();
  for (int i = 0; i < 4; ++i) d.R(i, i) = w.r_u[static_cast<std::size_t>(i)];

  d.P = dare(d.Aaug, d.Baug, d.Qaug, d.R);
  const Eigen::Matrix4d S = d.R + d.Baug.transpose() * d.P * d.Baug;
  const Eigen::Matrix<double, 4, 14> K = S.ldlt().solve(d.Baug.transpose() * d.P * d.Aaug);
  d.Kx = K.leftCols<10>();
  d.Kxi = K.rightCols<4>();

  // set point matrix (continuous model: the same equilibria as the ZOH model)
  Eigen::Matrix<double, 14, 14> Msp = Eigen::Matrix<double, 14, 14>::Zero();
  Msp.topLeftCorner<10, 10>() = d.model.A;
  Msp.topRightCorner<10, 4>() = d.model.B;
  Msp.bottomLeftCorner<4, 10>() = d.C;
  const Eigen::FullPivLU<Eigen::Matrix<double, 14, 14>> lu(Msp);
  if (!lu.isInvertible()) throw std::runtime_error("design_autopilot: set-point matrix is singular");
  const Eigen::Matrix<double, 14, 14> Minv = lu.inverse();
  d.X12 = Minv.topRightCorner<10, 4>();
  d.X22 = Minv.bottomRightCorner<4, 4>();
  // psi is a pure integrator that feeds nothing: its set point is psi* = psi_cmd alone.
  // Make that exact (the inverse gives it to rounding) so the firmware can use the
  // wrapped heading error in its place.
  Eigen::Matrix<double, 10, 1> epsi = Eigen::Matrix<double, 10, 1>::Zero();
  epsi(sim::dPsi) = 1;
  if ((d.X12.col(yPsi) - epsi).cwiseAbs().maxCoeff() > 1e-9 || d.X22.col(yPsi).cwiseAbs().maxCoeff() > 1e-9) {
    throw std::runtime_error("design_autopilot: the heading set point is not psi alone");
  }
  d.X12.col(yPsi) = epsi;
  d.X22.col(yPsi).setZero();
  d.N = d.X22 + d.Kx * d.X12;
  return d;
}

AutopilotMeasurement measure(const sim::AircraftState& x, const Eigen::Vector3d& wind_ned) {
  AutopilotMeasurement m;
  const Eigen::Vector4d q = x.segment<4>(sim::kE0).normalized();
  const Eigen::Vector3d e = sim::quaternion_to_euler(q);
  const Eigen::Vector3d vr = x.segment<3>(sim::kU) - sim::rotation(q).transpose() * wind_ned;
  m.u = vr(0);
  m.v = vr(1);
  m.w = vr(2);
  m.p = x(sim::kP);
  m.q = x(sim::kQ);
  m.r = x(sim::kR);
  m.phi = e(0);
  m.theta = e(1);
  m.psi = e(2);
  m.h = -x(sim::kPd);
  const Eigen::Vector3d vn = sim::rotation(q) * x.segment<3>(sim::kU);
  m.speed = std::hypot(vn(0), vn(1));
  m.course = std::atan2(vn(1), vn(0));
  return m;
}

void AutopilotDouble::reset(double v_cmd, double psi_cmd) {
  v_cmd_ = std::clamp(v_cmd, d_.limits.v_cmd_min, d_.limits.v_cmd_max);
  psi_cmd_ = wrap_pi(psi_cmd);
  xi_.setZero();
  sat_ = 0;
}

sim::Controls AutopilotDouble::step(const AutopilotMeasurement& m, double v_dot, double omega) {
  const double T = 1.0 / d_.rate_hz;
  const sim::Trim& t = d_.trim;
  v_cmd_ = std::clamp(v_cmd_ + v_dot * T, d_.limits.v_cmd_min, d_.limits.v_cmd_max);
  psi_cmd_ = wrap_pi(psi_cmd_ + omega * T);
  Eigen::Matrix<double, 10, 1> x;
  x(sim::dU) = m.u - t.x(sim::kU);
  x(sim::dV) = m.v;
  x(sim::dW) = m.w - t.x(sim::kW);
  x(sim::dP) = m.p;
  x(sim::dQ) = m.q;
  x(sim::dR) = m.r;
  x(sim::dPhi) = m.phi;
  x(sim::dTheta) = m.theta - t.alpha;  // theta* = alpha* + gamma, gamma = 0
  x(sim::dPsi) = wrap_pi(m.psi - psi_cmd_);
  x(sim::dH) = m.h - t.h;
  Eigen::Vector4d ys{v_cmd_ - t.Va, 0.0, 0.0, 0.0};  // psi enters as the wrapped error; h_cmd = h*
  const Eigen::Vector4d du = d_.N * ys - d_.Kx * x - d_.Kxi * xi_;
  Eigen::Vector4d u = t.u.vec() + du;
  sat_ = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(u(i)) > d_.limits.surface_max) sat_ |= 1u << i;
    u(i) = std::clamp(u(i), -d_.limits.surface_max, d_.limits.surface_max);
  }
  if (u(3) > d_.limits.throttle_max || u(3) < d_.limits.throttle_min) sat_ |= 1u << 3;
  u(3) = std::clamp(u(3), d_.limits.throttle_min, d_.limits.throttle_max);
  const Eigen::Vector4d err{m.speed - v_cmd_, wrap_pi(m.course - psi_cmd_), m.v, m.h - t.h};
  for (int j = 0; j < 4; ++j) {
    const double lim = d_.limits.xi_max[static_cast<std::size_t>(j)];
    xi_(j) = std::clamp(xi_(j) + T * err(j), -lim, lim);
  }
  return sim::Controls::from(u);
}

fa::AutopilotInput to_fixed(const AutopilotMeasurement& m, double v_dot, double omega) {
  using fx::host::to_q;
  fa::AutopilotInput in;
  in.u = to_q<16>(m.u);
  in.v = to_q<16>(m.v);
  in.w = to_q<16>(m.w);
  in.p = to_q<24>(m.p);
  in.q = to_q<24>(m.q);
  in.r = to_q<24>(m.r);
  in.phi = to_q<29>(wrap_pi(m.phi));
  in.theta = to_q<29>(m.theta);
  in.psi = to_q<29>(wrap_pi(m.psi));
  in.h = to_q<16>(m.h);
  in.speed = to_q<16>(m.speed);
  in.course = to_q<29>(wrap_pi(m.course));
  in.v_dot = to_q<16>(v_dot);
  in.omega = to_q<24>(omega);
  return in;
}

AutopilotMeasurement from_fixed(const fa::AutopilotInput& in) {
  using fx::host::to_double;
  AutopilotMeasurement m;
  m.u = to_double(in.u);
  m.v = to_double(in.v);
  m.w = to_double(in.w);
  m.p = to_double(in.p);
  m.q = to_double(in.q);
  m.r = to_double(in.r);
  m.phi = to_double(in.phi);
  m.theta = to_double(in.theta);
  m.psi = to_double(in.psi);
  m.h = to_double(in.h);
  m.speed = to_double(in.speed);
  m.course = to_double(in.course);
  return m;
}

sim::Controls to_controls(const fa::AutopilotOutput& out) {
  using fx::host::to_double;
  return sim::Controls{to_double(out.surface[0]), to_double(out.surface[1]), to_double(out.surface[2]),
                       to_double(out.throttle)};
}

fa::AutopilotConfig make_autopilot_config(const AutopilotDesign& d) {
  using fx::host::to_q;
  auto gain = [](double g, const char* what) {
    if (!(std::fabs(g) < 127.99)) throw std::invalid_argument(std::string("make_autopilot_config: gain out of Q7.24: ") + what);
    return to_q<24>(g);
  };
  fa::AutopilotConfig c;
  c.rate_hz = static_cast<std::uint32_t>(std::lround(d.rate_hz));
  c.period = to_q<30>(1.0 / d.rate_hz);
  const sim::Trim& t = d.trim;
  c.u_trim = to_q<16>(t.x(sim::kU));
  c.w_trim = to_q<16>(t.x(sim::kW));
  c.speed_trim = to_q<16>(t.Va);
  c.theta_trim = to_q<29>(t.alpha);
  c.h_ref = to_q<16>(t.h);
  c.surface_trim = {to_q<29>(t.u.de), to_q<29>(t.u.da), to_q<29>(t.u.dr)};
  c.throttle_trim = to_q<30>(t.u.dt);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    for (std::size_t j = 0; j < 10; ++j) c.kx[i][j] = gain(d.Kx(ii, static_cast<Eigen::Index>(j)), "Kx");
    for (std::size_t j = 0; j < 4; ++j) {
      c.kxi[i][j] = gain(d.Kxi(ii, static_cast<Eigen::Index>(j)), "Kxi");
      c.n[i][j] = (j == yPsi || j == ySide) ? fx::Q<24>::zero() : gain(d.N(ii, static_cast<Eigen::Index>(j)), "N");
    }
  }
  c.surface_max = to_q<29>(d.limits.surface_max);
  c.throttle_min = to_q<30>(d.limits.throttle_min);
  c.throttle_max = to_q<30>(d.limits.throttle_max);
  c.v_cmd_min = to_q<16>(d.limits.v_cmd_min);
  c.v_cmd_max = to_q<16>(d.limits.v_cmd_max);
  for (std::size_t j = 0; j < 4; ++j) c.xi_max[j] = to_q<20>(d.limits.xi_max[j]);
  if (c.validate() != fa::ApConfigError::Ok) throw std::invalid_argument("make_autopilot_config: invalid configuration");
  return c;
}

std::string autopilot_config_header(const fa::AutopilotConfig& c, const std::string& fn, const std::string& comment) {
  std::ostringstream o;
  auto raw = [&](const char* type, std::int32_t r) {
    o << type << "::from_raw(" << (r == INT32_MIN ? std::string("-2147483647 - 1") : std::to_string(r)) << ")";
  };
  auto row = [&](const auto& arr, const char* type) {
    o << "{";
    for (std::size_t j = 0; j < arr.size(); ++j) {
      if (j) o << ", ";
      raw(type, arr[j].raw);
    }
    o << "}";
  };
  auto mat = [&](const char* name, const auto& m) {
    o << "  c." << name << " = {{\n";
    for (const auto& r : m) {
      o << "      ";
      row(r, "ApGain");
      o << ",\n";
    }
    o << "  }};\n";
  };
  auto field = [&](const char* name, const char* type, std::int32_t r) {
    o << "  c." << name << " = ";
    raw(type, r);
    o << ";\n";
  };
  o << "// Generated by formation-autopilot-config (host_sim/design/autopilot_design.cpp,\n"
    << "// design::autopilot_config_header). Do not edit: regenerate it, test_autopilot_fixed\n"
    << "// checks that it equals the host design.\n";
  std::istringstream cs(comment);
  for (std::string line; std::getline(cs, line);) o << "// " << line << "\n";
  o << "#pragma once\n\n#include \"autopilot/autopilot.hpp\"\n\nnamespace fa {\n\n"
    << "[[nodiscard]] constexpr AutopilotConfig " << fn << "() noexcept {\n"
    << "  AutopilotConfig c{};\n"
    << "  c.rate_hz = " << c.rate_hz << ";\n";
  field("period", "fx::Coef", c.period.raw);
  field("u_trim", "fx::Vel", c.u_trim.raw);
  field("w_trim", "fx::Vel", c.w_trim.raw);
  field("speed_trim", "fx::Vel", c.speed_trim.raw);
  field("theta_trim", "fx::Angle", c.theta_trim.raw);
  field("h_ref", "fx::Dist", c.h_ref.raw);
  o << "  c.surface_trim = ";
  row(c.surface_trim, "fx::Angle");
  o << ";\n";
  field("throttle_trim", "fx::Unit", c.throttle_trim.raw);
  mat("kx", c.kx);
  mat("kxi", c.kxi);
  mat("n", c.n);
  field("surface_max", "fx::Angle", c.surface_max.raw);
  field("throttle_min", "fx::Unit", c.throttle_min.raw);
  field("throttle_max", "fx::Unit", c.throttle_max.raw);
  field("v_cmd_min", "fx::Vel", c.v_cmd_min.raw);
  field("v_cmd_max", "fx::Vel", c.v_cmd_max.raw);
  o << "  c.xi_max = ";
  row(c.xi_max, "ApValue");
  o << ";\n  return c;\n}\n\n}  // namespace fa\n";
  return o.str();
}

}  // namespace design
