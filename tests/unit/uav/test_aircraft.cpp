// The six-degree-of-freedom Aerosonde (host_sim/world/aircraft.hpp, trim.hpp): trim
// residuals, the trim against the published one, the linearisation against finite
// differences of the nonlinear model and against the published matrices, the linear
// plant against the nonlinear one, and the parameter header against the data file.
// Tolerances and why: docs/uav.md, "Checks of the model".
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "world/aircraft.hpp"
#include "world/trim.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

const sim::AircraftParams kP{};

const sim::Trim& trim25() {
  static const sim::Trim t = sim::compute_trim(kP, 25.0, 0.0, 100.0);
  return t;
}

}  // namespace

TEST_GROUP(Aircraft){};

TEST(Aircraft, TrimResiduals) {
  const sim::Trim& t = trim25();
  const sim::AircraftState& d = t.xdot;
  // Newton on (alpha, de, dt, da, dr) zeroes these to rounding.
  for (int i : {sim::kU, sim::kW, sim::kP, sim::kQ, sim::kR}) CHECK(std::fabs(d(i)) < 1e-10);
  // Level, straight, at Va: the position rate is (Va, 0, 0), the attitude constant.
  DOUBLES_EQUAL(25.0, d(sim::kPn), 1e-9);
  DOUBLES_EQUAL(0.0, d(sim::kPe), 1e-12);
  DOUBLES_EQUAL(0.0, d(sim::kPd), 1e-9);
  for (int i = sim::kE0; i <= sim::kE3; ++i) DOUBLES_EQUAL(0.0, d(i), 1e-15);
  // The side force of da, dr is not cancelled with beta = phi = 0 (docs/uav.md): the
  // one residual, measured 1.6e-3 m/s^2 (also in the data file's notes).
  std::printf("\n  trim v_dot residual %.3e m/s^2, %d Newton iterations\n", d(sim::kV), t.iterations);
  CHECK(std::fabs(d(sim::kV)) < 2e-3);
  const sim::AirData a = sim::air_data(t.x);
  DOUBLES_EQUAL(25.0, a.Va, 1e-12);
  DOUBLES_EQUAL(0.0, a.beta, 1e-15);
}

TEST(Aircraft, TrimMatchesPublished) {
  const sim::Trim& t = trim25();
  const sim::PublishedAerosonde pub;
  // The published values are printed to 6 decimals: 5e-7 of rounding, plus their own
  // solver's convergence (SLSQP). Measured differences are below 1e-6 except dr, which
  // the published least-squares trim spreads with the v_dot residual (1.0e-5).
  DOUBLES_EQUAL(pub.alpha, t.alpha, 1e-6);
  DOUBLES_EQUAL(pub.u, t.x(sim::kU), 1e-6);
  DOUBLES_EQUAL(pub.w, t.x(sim::kW), 1e-6);
  DOUBLES_EQUAL(pub.e0, t.x(sim::kE0), 1e-6);
  DOUBLES_EQUAL(pub.e2, t.x(sim::kE2), 1e-6);
  DOUBLES_EQUAL(pub.delta_e, t.u.de, 1e-6);
  DOUBLES_EQUAL(pub.delta_t, t.u.dt, 1e-6);
  DOUBLES_EQUAL(pub.delta_a, t.u.da, 1e-6);
  DOUBLES_EQUAL(pub.delta_r, t.u.dr, 1.2e-5);
  std::printf("\n  trim alpha %.8f de %.8f dt %.8f da %.8f dr %.8f T %.6f N Q %.6f Nm\n", t.alpha, t.u.de, t.u.dt,
              t.u.da, t.u.dr, sim::forces_moments(kP, t.x, t.u).thrust, sim::forces_moments(kP, t.x, t.u).prop_torque);
}

TEST(Aircraft, QuaternionEulerRoundTrip) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ang(-1.4, 1.4);
  for (int k = 0; k < 1000; ++k) {
    const double phi = ang(rng) * 2, th = ang(rng), psi = ang(rng) * 2;
    const Eigen::Vector3d e = sim::quaternion_to_euler(sim::euler_to_quaternion(phi, th, psi));
    DOUBLES_EQUAL(phi, e(0), 1e-12);
    DOUBLES_EQUAL(th, e(1), 1e-12);
    DOUBLES_EQUAL(psi, e(2), 1e-12);
    // The rotation of the quaternion is that of the 3-2-1 Euler angles.
    const Eigen::Matrix3d R = sim::rotation(sim::euler_to_quaternion(phi, th, psi));
    const Eigen::Matrix3d Re = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
    CHECK((R - Re).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST(Aircraft, LinearisationPredictsTheNonlinearModel) {
  // The Jacobians against the nonlinear model itself: for a random perturbation d of
  // size s, f(x* + d) - f(x*) - [A B] d is the second-order remainder, so it must be
  // O(s^2): its ratio to s^2 stays bounded and halving s quarters it.
  const sim::Trim& t = trim25();
  const sim::EulerState xe = sim::to_euler(t.x);
  const sim::Linearisation L = sim::linearise(kP, xe, t.u);
  const sim::EulerState f0 = sim::euler_derivative(kP, xe, t.u);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0, 1);
  double worst_ratio = 0;
  for (int k = 0; k < 50; ++k) {
    Eigen::Matrix<double, 16, 1> dir;
    for (int i = 0; i < 16; ++i) dir(i) = n01(rng);
    dir.normalize();
    double rem[2];
    for (int h = 0; h < 2; ++h) {
      const double s = h == 0 ? 1e-3 : 5e-4;
      const sim::EulerState dx = s * dir.head<12>();
      const Eigen::Vector4d du = s * dir.tail<4>();
      const sim::EulerState f = sim::euler_derivative(kP, xe + dx, sim::Controls::from(t.u.vec() + du));
      rem[h] = (f - f0 - L.A * dx - L.B * du).norm();
    }
    worst_ratio = std::max(worst_ratio, rem[0] / 1e-6);
    CHECK(rem[0] < 1e-6 * 2e3);  // |second derivatives| of the model are O(1e3) (p_dot in p, Va)
    CHECK(rem[1] < rem[0] / 4 * 1.5 + 1e-11);
  }
  std::printf("\n  linearisation: worst |remainder| / s^2 = %.1f\n", worst_ratio);
  // The central-difference step does not matter: eps 1e-6 and 1e-4 agree to 1e-6.
  const sim::Linearisation L4 = sim::linearise(kP, xe, t.u, 1e-4);
  CHECK((L.A - L4.A).cwiseAbs().maxCoeff() < 1e-6);
  CHECK((L.B - L4.B).cwiseAbs().maxCoeff() < 1e-6);
}

TEST(Aircraft, LinearisationMatchesPublished) {
  // The published matrices come from the authors' solution code at their own trim,
  // printed to 6 decimals, and differ from an exact central difference in the 4th
  // significant digit (docs/uav.md). Tolerance: 0.2 % of the entry plus 2e-4 absolute,
  // with the one entry the published code evaluates differently checked analytically:
  // A_lon[w][theta] = dw_dot/dtheta = -g sin(theta*) cos(phi*) = -0.4913 (published
  // -0.4962, 1 % off; the data file notes the same for its own central difference).
  const sim::Trim& t = trim25();
  const sim::SplitModels s = sim::split_models(sim::linearise(kP, sim::to_euler(t.x), t.u));
  const sim::PublishedAerosonde pub;
  double worst = 0;
  auto check = [&](const char* name, double ours, double theirs, int i, int j) {
    const double tol = 2e-4 + 2e-3 * std::fabs(theirs);
    worst = std::max(worst, std::fabs(ours - theirs) / tol);
    if (!(std::fabs(ours - theirs) <= tol)) {
      const std::string msg = std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) +
                              "]: ours " + std::to_string(ours) + " published " + std::to_string(theirs);
      FAIL(msg.c_str());
    }
  };
  for (int i = 0; i < 5; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    for (int j = 0; j < 5; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      if (!(i == 1 && j == 3)) check("A_lon", s.A_lon(i, j), pub.A_lon[ui][uj], i, j);
      check("A_lat", s.A_lat(i, j), pub.A_lat[ui][uj], i, j);
    }
    for (int j = 0; j < 2; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      check("B_lon", s.B_lon(i, j), pub.B_lon[ui][uj], i, j);
      check("B_lat", s.B_lat(i, j), pub.B_lat[ui][uj], i, j);
    }
  }
  const double theta = t.alpha;
  DOUBLES_EQUAL(-kP.gravity * std::sin(theta), s.A_lon(1, 3), 1e-6);
  DOUBLES_EQUAL(pub.A_lon[1][3], s.A_lon(1, 3), 0.011 * std::fabs(pub.A_lon[1][3]));
  std::printf("\n  linearisation vs published: worst |diff| / tolerance = %.2f\n", worst);
}

TEST(Aircraft, RK4StepHoldsTrimAndConvergesWithStep) {
  const sim::Trim& t = trim25();
  sim::AircraftState x = t.x;
  for (int k = 0; k < 1000; ++k) x = sim::aircraft_step(kP, x, t.u, 0.01);  // 10 s
  // The v_dot residual drifts the sideslip slowly (1.6e-3 m/s^2); the longitudinal
  // states stay at trim.
  DOUBLES_EQUAL(250.0, x(sim::kPn), 0.05);
  DOUBLES_EQUAL(-100.0, x(sim::kPd), 0.05);
  DOUBLES_EQUAL(t.x(sim::kU), x(sim::kU), 1e-3);
  DOUBLES_EQUAL(t.x(sim::kW), x(sim::kW), 1e-3);
  DOUBLES_EQUAL(1.0, x.segment<4>(sim::kE0).norm(), 1e-14);
  // RK4 is fourth order: a manoeuvre integrated at 0.02 s and 0.01 s against 0.0025 s.
  sim::Controls u = t.u;
  u.da += 0.02;
  u.de -= 0.02;
  auto fly = [&](double dt) {
    sim::AircraftState s = t.x;
    const int n = static_cast<int>(std::lround(2.0 / dt));
    for (int k = 0; k < n; ++k) s = sim::aircraft_step(kP, s, u, dt);
    return s;
  };
  const sim::AircraftState ref = fly(0.0025);
  const double e1 = (fly(0.02) - ref).norm(), e2 = (fly(0.01) - ref).norm();
  std::printf("\n  RK4 errors over 2 s: dt 0.02 -> %.3e, dt 0.01 -> %.3e (ratio %.1f)\n", e1, e2, e1 / e2);
  CHECK(e1 / e2 > 12);  // 16 for a clean fourth-order method
}

TEST(Aircraft, SteadyWindMovesTheGroundTrack) {
  // With a steady wind the air-relative motion is the same; the ground track drifts by
  // the wind.
  const sim::Trim& t = trim25();
  const Eigen::Vector3d wind{0, 5, 0};  // 5 m/s from the west, NED
  sim::AircraftState x = t.x;
  x(sim::kV) = -5;  // body velocity = air-relative (trim) + wind in body axes
  x.segment<3>(sim::kU) = t.x.segment<3>(sim::kU) + sim::rotation(t.x.segment<4>(sim::kE0)).transpose() * wind;
  const sim::AirData a = sim::air_data(x, wind);
  DOUBLES_EQUAL(25.0, a.Va, 1e-9);
  DOUBLES_EQUAL(t.alpha, a.alpha, 1e-9);
  DOUBLES_EQUAL(0.0, a.beta, 1e-9);
  for (int k = 0; k < 500; ++k) x = sim::aircraft_step(kP, x, t.u, 0.01, 1, wind);
  DOUBLES_EQUAL(125.0, x(sim::kPn), 0.05);
  DOUBLES_EQUAL(25.0, x(sim::kPe), 0.05);
}

TEST(Aircraft, LinearPlantFollowsTheNonlinearOneForSmallInputs) {
  const sim::Trim& t = trim25();
  const sim::DesignModel m = sim::design_model(sim::linearise(kP, sim::to_euler(t.x), t.u));
  sim::LinearAircraft lin(t, m);
  lin.reset(t.x);
  sim::AircraftState x = t.x;
  double worst = 0, largest = 0;
  for (int k = 0; k < 300; ++k) {  // 3 s of small doublets
    sim::Controls u = t.u;
    const double s = (k / 50) % 2 == 0 ? 1.0 : -1.0;
    u.de += 0.005 * s;
    u.da += 0.003 * s;
    u.dr -= 0.003 * s;
    u.dt += 0.02 * s;
    x = sim::aircraft_step(kP, x, u, 0.01);
    lin.step(u, 0.01);
    const auto dn = sim::design_perturbation(t, x);
    worst = std::max(worst, (dn - lin.perturbation()).cwiseAbs().maxCoeff());
    largest = std::max(largest, dn.cwiseAbs().maxCoeff());
  }
  std::printf("\n  linear vs nonlinear plant, 3 s doublets: largest perturbation %.3f, worst difference %.4f\n",
              largest, worst);
  CHECK(largest > 0.1);         // the doublets did move the aircraft
  CHECK(worst < 0.05 * largest);  // and the linear plant followed within 5 %
  const sim::AircraftState xl = lin.state();
  DOUBLES_EQUAL(x(sim::kPn), xl(sim::kPn), 0.05);
  DOUBLES_EQUAL(x(sim::kPe), xl(sim::kPe), 0.05);
}

TEST(Aircraft, ParameterHeaderMatchesTheDataFile) {
  // host_sim/world/aerosonde_params.hpp carries the values of the project's copy of the
  // data file (host_sim/scenarios/aircraft/aerosonde.toml): they must not drift apart.
  const toml::table tb = toml::parse_file(FORMATION_AIRCRAFT_TOML);
  auto v = [&](const char* sec, const char* key) { return tb[sec][key].value<double>().value_or(-1e300); };
  const sim::AircraftParams& p = kP;
  const struct {
    const char* sec;
    const char* key;
    double val;
  } rows[] = {
      {"physical", "mass", p.mass}, {"physical", "Jx", p.Jx}, {"physical", "Jy", p.Jy}, {"physical", "Jz", p.Jz},
      {"physical", "Jxz", p.Jxz}, {"physical", "S_wing", p.S_wing}, {"physical", "b", p.b}, {"physical", "c", p.c},
      {"physical", "rho", p.rho}, {"physical", "e", p.e}, {"physical", "gravity", p.gravity},
      {"physical", "AR", p.AR()},
      {"longitudinal", "C_L_0", p.C_L_0}, {"longitudinal", "C_m_0", p.C_m_0},
      {"longitudinal", "C_L_alpha", p.C_L_alpha}, {"longitudinal", "C_m_alpha", p.C_m_alpha},
      {"longitudinal", "C_L_q", p.C_L_q}, {"longitudinal", "C_D_q", p.C_D_q}, {"longitudinal", "C_m_q", p.C_m_q},
      {"longitudinal", "C_L_delta_e", p.C_L_delta_e}, {"longitudinal", "C_D_delta_e", p.C_D_delta_e},
      {"longitudinal", "C_m_delta_e", p.C_m_delta_e}, {"longitudinal", "M", p.M},
      {"longitudinal", "alpha0", p.alpha0}, {"longitudinal", "C_D_p", p.C_D_p},
      {"lateral", "C_Y_0", p.C_Y_0}, {"lateral", "C_ell_0", p.C_ell_0}, {"lateral", "C_n_0", p.C_n_0},
      {"lateral", "C_Y_beta", p.C_Y_beta}, {"lateral", "C_ell_beta", p.C_ell_beta},
      {"lateral", "C_n_beta", p.C_n_beta}, {"lateral", "C_Y_p", p.C_Y_p}, {"lateral", "C_ell_p", p.C_ell_p},
      {"lateral", "C_n_p", p.C_n_p}, {"lateral", "C_Y_r", p.C_Y_r}, {"lateral", "C_ell_r", p.C_ell_r},
      {"lateral", "C_n_r", p.C_n_r}, {"lateral", "C_Y_delta_a", p.C_Y_delta_a},
      {"lateral", "C_ell_delta_a", p.C_ell_delta_a}, {"lateral", "C_n_delta_a", p.C_n_delta_a},
      {"lateral", "C_Y_delta_r", p.C_Y_delta_r}, {"lateral", "C_ell_delta_r", p.C_ell_delta_r},
      {"lateral", "C_n_delta_r", p.C_n_delta_r},
      {"propulsion", "D_prop", p.D_prop}, {"propulsion", "KV", p.KV}, {"propulsion", "KQ", p.KQ},
      {"propulsion", "R_motor", p.R_motor}, {"propulsion", "i0", p.i0}, {"propulsion", "V_max", p.V_max},
      {"propulsion", "C_Q2", p.C_Q2}, {"propulsion", "C_Q1", p.C_Q1}, {"propulsion", "C_Q0", p.C_Q0},
      {"propulsion", "C_T2", p.C_T2}, {"propulsion", "C_T1", p.C_T1}, {"propulsion", "C_T0", p.C_T0},
  };
  for (const auto& r : rows) {
    const double f = v(r.sec, r.key);
    if (!(std::fabs(f - r.val) <= 1e-12 * std::max(1.0, std::fabs(f)))) {
      FAIL((std::string(r.sec) + "." + r.key + " differs from the header").c_str());
    }
  }
  const sim::InertiaGammas g = sim::inertia_gammas(p);
  DOUBLES_EQUAL(v("inertia_gammas", "gamma1"), g.g[1], 1e-12);
  DOUBLES_EQUAL(v("inertia_gammas", "gamma8"), g.g[8], 1e-12);
}
