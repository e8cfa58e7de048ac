// The NZSP-LQR autopilot design (host_sim/design/autopilot_design.hpp): the Riccati
// solution, the closed-loop eigenvalues, the set-point solve, and the steady state of
// step commands in speed and heading (altitude held, zero body-y velocity) on the
// linear and on the nonlinear plant.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "design/autopilot_design.hpp"
#include "world/aircraft.hpp"
#include "world/trim.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

const design::AutopilotDesign& ap() {
  static const design::AutopilotDesign d = design::design_autopilot(sim::AircraftParams{});
  return d;
}

struct StepResult {
  double V, psi, v, h, course;
  double max_surface, max_throttle_dev, min_h, max_h;
  double t_settle_V, t_settle_psi;  // last time outside 2 % / 0.01 rad of the final command
};

/// Fly `seconds` with the commands stepped to (V, psi) at t = 0 from trim.
template <class Plant>
StepResult fly_step(Plant& plant, double V, double psi, double seconds, double vdot = 0, double omega = 0) {
  const design::AutopilotDesign& d = ap();
  design::AutopilotDouble a(d);
  a.reset(V, psi);
  const double T = 1.0 / d.rate_hz;
  StepResult r{};
  r.min_h = 1e9;
  r.max_h = -1e9;
  const long n = std::lround(seconds * d.rate_hz);
  for (long k = 0; k < n; ++k) {
    const design::AutopilotMeasurement m = design::measure(plant.state());
    const sim::Controls u = a.step(m, vdot, omega);
    r.max_surface = std::max({r.max_surface, std::fabs(u.de - d.trim.u.de), std::fabs(u.da - d.trim.u.da),
                              std::fabs(u.dr - d.trim.u.dr)});
    r.max_throttle_dev = std::max(r.max_throttle_dev, std::fabs(u.dt - d.trim.u.dt));
    r.min_h = std::min(r.min_h, m.h);
    r.max_h = std::max(r.max_h, m.h);
    if (std::fabs(m.speed - a.v_cmd()) > 0.02 * std::fabs(a.v_cmd() - d.trim.Va) + 1e-3) r.t_settle_V = static_cast<double>(k) * T;
    if (std::fabs(std::remainder(m.course - a.psi_cmd(), 2 * std::numbers::pi)) > 0.01) r.t_settle_psi = static_cast<double>(k) * T;
    plant.step(u, T);
  }
  const design::AutopilotMeasurement m = design::measure(plant.state());
  r.V = m.speed;
  r.psi = m.psi;
  r.course = m.course;
  r.v = m.v;
  r.h = m.h;
  return r;
}

/// The nonlinear aircraft behind the interface of sim::LinearAircraft.
struct NonlinearPlant {
  sim::AircraftParams p{};
  sim::AircraftState x;
  explicit NonlinearPlant(const sim::AircraftState& x0) : x(x0) {}
  void step(const sim::Controls& u, double dt) { x = sim::aircraft_step(p, x, u, dt); }
  [[nodiscard]] sim::AircraftState state() const { return x; }
};

void report(const char* what, const StepResult& r) {
  std::printf("\n  %s: V %.5f psi %.5f v %.2e h %.4f [%.3f, %.3f]; settle V %.1f s psi %.1f s; max |dsurf| %.3f rad, "
              "|dthr| %.3f",
              what, r.V, r.psi, r.v, r.h, r.min_h, r.max_h, r.t_settle_V, r.t_settle_psi, r.max_surface,
              r.max_throttle_dev);
}

}  // namespace

TEST_GROUP(AutopilotDesign){};

TEST(AutopilotDesign, RiccatiResidualIsRounding) {
  const design::AutopilotDesign& d = ap();
  const double res = design::dare_residual(d.Aaug, d.Baug, d.Qaug, d.R, d.P);
  std::printf("\n  DARE relative residual %.2e, |P|max %.3e\n", res, d.P.cwiseAbs().maxCoeff());
  CHECK(res < 1e-9);
  CHECK((d.P - d.P.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * d.P.cwiseAbs().maxCoeff());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(d.P);
  CHECK(es.eigenvalues().minCoeff() > 0);
}

TEST(AutopilotDesign, DareSolvesAKnownScalarCase) {
  // p = q + a^2 p - a^2 b^2 p^2 / (r + b^2 p) for a = 1.1, b = 1, q = 1, r = 1:
  // p^2 - a^2 p - q ... closed form p = (q + (a^2 - 1) r + sqrt(...)) / 2 with r = b = 1:
  // p^2 - (a^2 + q - 1) p - q = 0 -> p = ((a^2 + q - 1) + sqrt((a^2 + q - 1)^2 + 4 q)) / 2.
  Eigen::MatrixXd A(1, 1), B(1, 1), Q(1, 1), R(1, 1);
  A << 1.1;
  B << 1;
  Q << 1;
  R << 1;
  const double k = 1.21 + 1 - 1;
  const double p = (k + std::sqrt(k * k + 4)) / 2;
  DOUBLES_EQUAL(p, design::dare(A, B, Q, R)(0, 0), 1e-12);
}

TEST(AutopilotDesign, ZohDiscretisationOfAnIntegrator) {
  Eigen::MatrixXd A(2, 2), B(2, 1), Ad, Bd;
  A << 0, 1, 0, 0;
  B << 0, 1;
  design::c2d_zoh(A, B, 0.1, Ad, Bd);
  DOUBLES_EQUAL(0.1, Ad(0, 1), 1e-15);
  DOUBLES_EQUAL(0.005, Bd(0, 0), 1e-15);
  DOUBLES_EQUAL(0.1, Bd(1, 0), 1e-15);
}

TEST(AutopilotDesign, ClosedLoopEigenvaluesInsideTheUnitCircle) {
  const Eigen::VectorXcd ev = ap().closed_loop_eigenvalues();
  double rmax = 0;
  for (Eigen::Index i = 0; i < ev.size(); ++i) rmax = std::max(rmax, std::abs(ev(i)));
  // The slowest mode as a continuous time constant at 100 Hz: -1 / (100 ln r).
  std::printf("\n  closed-loop spectral radius %.6f (slowest time constant %.1f s)\n", rmax,
              -1.0 / (ap().rate_hz * std::log(rmax)));
  CHECK(rmax < 1.0);
  CHECK(rmax < 0.9995);  // no mode slower than 20 s: the formation's are ~10 s (docs/uav.md)
}

TEST(AutopilotDesign, SetPointSolvesTheSteadyState) {
  const design::AutopilotDesign& d = ap();
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d ys = Eigen::Vector4d::Zero();
    ys(j) = 1;
    const Eigen::Matrix<double, 10, 1> xs = d.X12 * ys;
    const Eigen::Vector4d us = d.X22 * ys;
    CHECK((d.model.A * xs + d.model.B * us).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((d.C * xs - ys).cwiseAbs().maxCoeff() < 1e-9);
  }
  // +1 m/s of speed: nose down and more throttle (the data file's check of the same
  // solve with body u as the output: w* = -0.137 m/s, theta* = -0.0075, de* = +0.0207,
  // dt* = +0.0252; ours commands the airspeed V, within 1 % of u here).
  const Eigen::Matrix<double, 10, 1> xs = d.X12.col(design::yV);
  const Eigen::Vector4d us = d.X22.col(design::yV);
  std::printf("\n  +1 m/s: du %.4f dw %.4f dtheta %.5f de %.5f dt %.5f\n", xs(sim::dU), xs(sim::dW), xs(sim::dTheta),
              us(0), us(3));
  DOUBLES_EQUAL(-0.137, xs(sim::dW), 0.005);
  DOUBLES_EQUAL(-0.0075, xs(sim::dTheta), 0.0005);
  DOUBLES_EQUAL(0.0207, us(0), 0.001);
  DOUBLES_EQUAL(0.0252, us(3), 0.001);
  // The heading's set point is the heading alone (the firmware relies on it).
  DOUBLES_EQUAL(1.0, d.X12(sim::dPsi, design::yPsi), 0);
  CHECK(d.X22.col(design::yPsi).isZero(0));
  CHECK((d.N.col(design::yPsi) - d.Kx.col(sim::dPsi)).cwiseAbs().maxCoeff() < 1e-12);
}

TEST(AutopilotDesign, StepCommandsOnTheLinearPlant) {
  const design::AutopilotDesign& d = ap();
  sim::LinearAircraft plant(d.trim, d.model);
  plant.reset(d.trim.x);
  const StepResult r = fly_step(plant, 27.0, 0.4, 120.0);
  report("linear, V 27 psi 0.4", r);
  DOUBLES_EQUAL(27.0, r.V, 1e-4);
  DOUBLES_EQUAL(0.4, r.course, 1e-4);
  DOUBLES_EQUAL(0.4, r.psi, 1e-4);  // no wind: heading = course
  DOUBLES_EQUAL(0.0, r.v, 1e-4);
  DOUBLES_EQUAL(100.0, r.h, 1e-3);
  CHECK(r.max_h - r.min_h < 2.0);
  CHECK(r.max_surface < d.limits.surface_max);
}

TEST(AutopilotDesign, StepCommandsOnTheNonlinearPlant) {
  const design::AutopilotDesign& d = ap();
  NonlinearPlant plant(d.trim.x);
  const StepResult r = fly_step(plant, 27.0, 0.4, 120.0);
  report("nonlinear, V 27 psi 0.4", r);
  // The integrators remove the linearisation error and the v_dot trim residual.
  DOUBLES_EQUAL(27.0, r.V, 1e-4);
  DOUBLES_EQUAL(0.4, r.course, 1e-4);
  DOUBLES_EQUAL(0.0, r.v, 1e-3);
  DOUBLES_EQUAL(100.0, r.h, 1e-3);
  CHECK(r.max_h - r.min_h < 2.0);
  CHECK(r.max_surface < d.limits.surface_max);
}

TEST(AutopilotDesign, IntegratedRateCommandsOnTheNonlinearPlant) {
  // The formation's interface: v_dot and omega integrated into the commands. 0.05 m/s^2
  // and 0.02 rad/s for 20 s, then held: +1 m/s and +0.4 rad.
  const design::AutopilotDesign& d = ap();
  NonlinearPlant plant(d.trim.x);
  design::AutopilotDouble a(d);
  a.reset(d.trim.Va, 0);
  const double T = 1.0 / d.rate_hz;
  for (int k = 0; k < 12000; ++k) {
    const bool ramp = k < 2000;
    plant.step(a.step(design::measure(plant.state()), ramp ? 0.05 : 0.0, ramp ? 0.02 : 0.0), T);
  }
  const design::AutopilotMeasurement m = design::measure(plant.state());
  DOUBLES_EQUAL(26.0, a.v_cmd(), 1e-9);
  DOUBLES_EQUAL(0.4, a.psi_cmd(), 1e-9);
  DOUBLES_EQUAL(26.0, m.speed, 1e-4);
  DOUBLES_EQUAL(0.4, m.course, 1e-4);
  DOUBLES_EQUAL(100.0, m.h, 1e-3);
}

TEST(AutopilotDesign, HeadingCommandsWrapAroundPi) {
  // A command across +-pi turns the short way.
  const design::AutopilotDesign& d = ap();
  sim::EulerState xe = sim::to_euler(d.trim.x);
  xe(sim::ePsi) = 3.0;
  NonlinearPlant plant(sim::from_euler(xe));
  const StepResult r = fly_step(plant, 25.0, -3.0, 120.0);
  report("nonlinear, psi 3.0 -> -3.0", r);
  DOUBLES_EQUAL(-3.0, r.course, 1e-4);
  CHECK(r.max_surface < d.limits.surface_max);
}
