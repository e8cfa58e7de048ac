// The fixed-point autopilot (firmware/autopilot) against its double-precision oracle
// (design::AutopilotDouble): one step from random states within a derived bound, the
// whole closed loop on the nonlinear aircraft, the command integration, the limits and
// the configuration's error values.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "autopilot/aerosonde_config.hpp"
#include "autopilot/autopilot.hpp"
#include "design/autopilot_design.hpp"
#include "fixed/host_convert.hpp"
#include "world/aircraft.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

const design::AutopilotDesign& ap() {
  static const design::AutopilotDesign d = design::design_autopilot(sim::AircraftParams{});
  return d;
}

/// Bound on |fixed - double| of control i for one step with state x (design units),
/// set point ys and integrators xi (docs/uav.md, "Fixed-point autopilot"):
///  - the state in Q11.20: rates, angles and the heading error rounded (2^-21); u, w, h
///    and the speed set point also carry the Q15.16 rounding of their trim (2^-17);
///  - each gain rounded to Q7.24 (2^-25) times the value it multiplies;
///  - the integrator narrowed to Q11.20 (2^-21);
///  - the trim control rounded (2^-30) and the result rounded once (2^-30).
double bound(int i, const Eigen::Matrix<double, 10, 1>& x, double ys_v, const Eigen::Vector4d& xi) {
  const design::AutopilotDesign& d = ap();
  const double q17 = std::ldexp(1.0, -17), q21 = std::ldexp(1.0, -21), q25 = std::ldexp(1.0, -25);
  double b = 2 * std::ldexp(1.0, -30);
  for (int j = 0; j < 10; ++j) {
    const bool trim_rounded = j == sim::dU || j == sim::dW || j == sim::dH;
    b += std::fabs(d.Kx(i, j)) * (trim_rounded ? q17 : q21) + q25 * std::fabs(x(j));
  }
  for (int j = 0; j < 4; ++j) b += std::fabs(d.Kxi(i, j)) * q21 + q25 * std::fabs(xi(j));
  b += std::fabs(d.N(i, design::yV)) * q17 + q25 * std::fabs(ys_v);
  return b;
}

}  // namespace

TEST_GROUP(AutopilotFixed){};

TEST(AutopilotFixed, ConfigurationErrorsAreValues) {
  const fa::AutopilotConfig good = design::make_autopilot_config(ap());
  CHECK(good.validate() == fa::ApConfigError::Ok);
  fa::Autopilot a;
  CHECK(!a.configured());
  const fa::AutopilotOutput o = a.step({});
  CHECK(o.flags == fa::kApUnconfigured);
  CHECK(o.throttle == fx::Unit::zero());
  fa::AutopilotConfig c = good;
  c.rate_hz = 0;
  CHECK(a.configure(c) == fa::ApConfigError::RateOutOfRange);
  c = good;
  c.period = fx::Coef::zero();
  CHECK(a.configure(c) == fa::ApConfigError::BadPeriod);
  c = good;
  c.surface_max = fx::Angle::zero();
  CHECK(a.configure(c) == fa::ApConfigError::BadLimits);
  c = good;
  c.throttle_max = c.throttle_min;
  CHECK(a.configure(c) == fa::ApConfigError::BadLimits);
  c = good;
  c.v_cmd_max = c.v_cmd_min;
  CHECK(a.configure(c) == fa::ApConfigError::BadLimits);
  c = good;
  c.xi_max[2] = fx::Q<20>::from_raw(-1);
  CHECK(a.configure(c) == fa::ApConfigError::BadIntegrator);
  // the gain bound behind the plain 64-bit sums: per control, sum |raw| < 2^32 over the
  // 16 gains used (n_V, n_h, kx, kxi); 16 x 268435455 passes, 16 x 2^28 = 2^32 does not
  c = good;
  const auto fill = [&](std::int32_t raw) {
    c.n[1][fa::oV] = c.n[1][fa::oH] = fa::ApGain::from_raw(raw);
    for (auto& g : c.kx[1]) g = fa::ApGain::from_raw(raw);
    for (auto& g : c.kxi[1]) g = fa::ApGain::from_raw(-raw);
  };
  fill(268435455);
  c.n[1][fa::oPsi] = fa::ApGain::max();  // unused by the step: not counted
  CHECK(c.validate() == fa::ApConfigError::Ok);
  fill(268435456);
  CHECK(a.configure(c) == fa::ApConfigError::GainsTooLarge);
  CHECK(good.validate() == fa::ApConfigError::Ok);
  CHECK(!a.configured());  // every failure kept the (absent) previous configuration
  CHECK(a.configure(good) == fa::ApConfigError::Ok);
  CHECK(a.configured());
}

TEST(AutopilotFixed, OneStepMatchesTheOracleWithinTheBound) {
  const design::AutopilotDesign& d = ap();
  const fa::AutopilotConfig cfg = design::make_autopilot_config(d);
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u01(-1, 1);
  double worst = 0;
  int saturated = 0, flag_mismatch = 0;
  for (int k = 0; k < 20000; ++k) {
    // a random flight state around trim (perturbations up to what the formation flies)
    design::AutopilotMeasurement m;
    const double v0 = 25 + 4 * u01(rng), psi0 = std::numbers::pi * u01(rng);
    m.u = d.trim.x(sim::kU) + u01(rng);
    m.v = 0.5 * u01(rng);
    m.w = d.trim.x(sim::kW) + 0.5 * u01(rng);
    m.p = 0.1 * u01(rng);
    m.q = 0.1 * u01(rng);
    m.r = 0.1 * u01(rng);
    m.phi = 0.2 * u01(rng);
    m.theta = d.trim.alpha + 0.05 * u01(rng);
    m.psi = psi0 + 0.3 * u01(rng);
    m.h = d.trim.h + 2 * u01(rng);
    m.speed = 25 + u01(rng);
    m.course = m.psi + 0.05 * u01(rng);
    const double vdot = u01(rng), omega = 0.2 * u01(rng);
    // both start from the same (quantised) commands and see the same quantised input
    const fa::AutopilotInput in = design::to_fixed(m, vdot, omega);
    const design::AutopilotMeasurement mq = design::from_fixed(in);
    fa::Autopilot fxap;
    CHECK(fxap.configure(cfg) == fa::ApConfigError::Ok);
    fxap.reset(fx::host::to_q<16>(v0), fx::host::to_q<29>(psi0));
    design::AutopilotDouble dbl(d);
    dbl.reset(fx::host::to_double(fx::host::to_q<16>(v0)), fx::host::to_double(fx::host::to_q<29>(psi0)));
    // a few steps so that the integrators are non-zero
    for (int s = 0; s < 3; ++s) {
      const fa::AutopilotOutput o = fxap.step(in);
      const sim::Controls cd = dbl.step(mq, fx::host::to_double(in.v_dot), fx::host::to_double(in.omega));
      const sim::Controls cf = design::to_controls(o);
      // the state the oracle used, for the bound
      Eigen::Matrix<double, 10, 1> x;
      x << mq.u - d.trim.x(sim::kU), mq.v, mq.w - d.trim.x(sim::kW), mq.p, mq.q, mq.r, mq.phi, mq.theta - d.trim.alpha,
          std::remainder(mq.psi - dbl.psi_cmd(), 2 * std::numbers::pi), mq.h - d.trim.h;
      const Eigen::Vector4d diff = cf.vec() - cd.vec();
      for (int i = 0; i < 4; ++i) {
        // the integrators before this step's update: the oracle's after minus T err
        const double b = bound(i, x, dbl.v_cmd() - d.trim.Va, dbl.integrators().cwiseAbs() + Eigen::Vector4d::Constant(1));
        worst = std::max(worst, std::fabs(diff(i)) / b);
        if (!(std::fabs(diff(i)) <= b)) {
          std::printf("\n  k %d step %d control %d: fixed %.9f double %.9f bound %.3e\n", k, s, i, cf.vec()(i),
                      cd.vec()(i), b);
          FAIL("fixed-point autopilot outside its bound");
        }
      }
      if ((o.flags & 0xF) != dbl.saturated()) ++flag_mismatch;  // only at a limit's edge
      if (o.flags & 0xF) ++saturated;
      DOUBLES_EQUAL(dbl.v_cmd(), fx::host::to_double(o.v_cmd), std::ldexp(1.0, -16));
      DOUBLES_EQUAL(0.0, std::remainder(dbl.psi_cmd() - fx::host::to_double(o.psi_cmd), 2 * std::numbers::pi),
                    std::ldexp(1.0, -28));
    }
  }
  std::printf("\n  fixed vs double, one step: worst |diff| / bound = %.3f (%d saturated steps)\n", worst, saturated);
  CHECK(saturated > 1000);  // the limits were exercised
  CHECK(saturated < 40000);  // and most steps are inside them
  CHECK(flag_mismatch * 100 <= saturated);
}

TEST(AutopilotFixed, ClosedLoopOnTheNonlinearAircraftTracksTheOracle) {
  // 120 s of formation-like commands (speed and turn-rate ramps) flown twice: by the
  // fixed-point autopilot and by the double one. Sensors are exact, so the difference
  // is the autopilot's arithmetic alone.
  const design::AutopilotDesign& d = ap();
  fa::Autopilot fxap;
  CHECK(fxap.configure(design::make_autopilot_config(d)) == fa::ApConfigError::Ok);
  fxap.reset(fx::host::to_q<16>(d.trim.Va), fx::Angle::zero());
  design::AutopilotDouble dbl(d);
  dbl.reset(d.trim.Va, 0);
  sim::AircraftState xf = d.trim.x, xd = d.trim.x;
  const sim::AircraftParams p{};
  const double T = 1.0 / d.rate_hz;
  double worst_pos = 0, worst_u = 0;
  for (int k = 0; k < 12000; ++k) {
    const double t = k * T;
    const double vdot = t < 10 ? 0.1 : (t < 30 ? -0.05 : 0.0);
    const double omega = t < 20 ? 0.03 : (t < 40 ? -0.05 : 0.0);
    const fa::AutopilotInput in = design::to_fixed(design::measure(xf), vdot, omega);
    const sim::Controls uf = design::to_controls(fxap.step(in));
    const sim::Controls ud = dbl.step(design::measure(xd), vdot, omega);
    worst_u = std::max(worst_u, (uf.vec() - ud.vec()).cwiseAbs().maxCoeff());
    xf = sim::aircraft_step(p, xf, uf, T);
    xd = sim::aircraft_step(p, xd, ud, T);
    worst_pos = std::max(worst_pos, (xf.head<3>() - xd.head<3>()).norm());
  }
  const design::AutopilotMeasurement mf = design::measure(xf);
  std::printf("\n  closed loop 120 s, fixed vs double: worst position %.2e m, worst control %.2e\n", worst_pos, worst_u);
  CHECK(worst_pos < 1e-2);
  CHECK(worst_u < 1e-4);
  // and the fixed-point loop itself reached its commands: 25 + 1 - 1 = 25 m/s,
  // 0.6 - 1.0 = -0.4 rad, altitude held
  DOUBLES_EQUAL(25.0, mf.speed, 1e-3);
  DOUBLES_EQUAL(-0.4, mf.course, 1e-3);
  DOUBLES_EQUAL(100.0, mf.h, 1e-2);
}

TEST(AutopilotFixed, CommandIntegrationAndClamps) {
  const design::AutopilotDesign& d = ap();
  const fa::AutopilotConfig cfg = design::make_autopilot_config(d);
  fa::Autopilot a;
  CHECK(a.configure(cfg) == fa::ApConfigError::Ok);
  a.reset(fx::host::to_q<16>(25.0), fx::host::to_q<29>(3.1));
  fa::AutopilotInput in = design::to_fixed(design::measure(d.trim.x), 0.5, 0.5);
  fa::AutopilotOutput o{};
  for (int k = 0; k < 100; ++k) o = a.step(in);  // 1 s
  // v_cmd += v_dot T exactly (Q16 x Q30 products, Q32 sum): 25.5 to 2^-16
  DOUBLES_EQUAL(25.5, fx::host::to_double(o.v_cmd), std::ldexp(1.0, -15));
  // psi wrapped through pi: 3.1 + 0.5 - 2 pi
  DOUBLES_EQUAL(3.6 - 2 * std::numbers::pi, fx::host::to_double(o.psi_cmd), 1e-7);
  // the speed command saturates at v_cmd_max with the flag
  in.v_dot = fx::host::to_q<16>(100.0);
  for (int k = 0; k < 100; ++k) o = a.step(in);
  DOUBLES_EQUAL(d.limits.v_cmd_max, fx::host::to_double(o.v_cmd), 1e-4);
  CHECK(o.flags & fa::kVcmdClamped);
  // extreme inputs: every output inside its limits, saturation flags set
  fa::AutopilotInput wild{};
  wild.u = fx::Vel::max();
  wild.p = fx::Rate::min();
  wild.phi = fx::Angle::max();
  wild.h = fx::Dist::min();
  wild.omega = fx::Rate::max();
  wild.v_dot = fx::Accel::min();
  for (int k = 0; k < 1000; ++k) {
    o = a.step(wild);
    for (const fx::Angle s : o.surface) CHECK(fx::abs(s) <= cfg.surface_max);
    CHECK(o.throttle >= cfg.throttle_min && o.throttle <= cfg.throttle_max);
  }
  CHECK((o.flags & 0xF) != 0);
  for (int j = 0; j < 4; ++j) {
    CHECK(std::llabs(a.integrator_q32(j)) <= static_cast<long long>(cfg.xi_max[static_cast<std::size_t>(j)].raw) * 4096);
  }
}

TEST(AutopilotFixed, CommittedConfigHeaderIsTheHostDesign) {
  // firmware/autopilot/aerosonde_config.hpp (what the target images and a node carry)
  // must be the design of this build: regenerate it with formation-autopilot-config
  // after changing the model, the weights or the limits. 1 LSB of slack per value for
  // a build whose floating point rounds differently (the sanitizer preset, -O0).
  const fa::AutopilotConfig h = fa::aerosonde_autopilot_config();
  const fa::AutopilotConfig d = design::make_autopilot_config(ap());
  long worst = 0;
  auto cmp = [&](std::int32_t a, std::int32_t b) { worst = std::max(worst, std::labs(static_cast<long>(a) - b)); };
  CHECK(h.rate_hz == d.rate_hz);
  cmp(h.period.raw, d.period.raw);
  cmp(h.u_trim.raw, d.u_trim.raw);
  cmp(h.w_trim.raw, d.w_trim.raw);
  cmp(h.speed_trim.raw, d.speed_trim.raw);
  cmp(h.theta_trim.raw, d.theta_trim.raw);
  cmp(h.h_ref.raw, d.h_ref.raw);
  cmp(h.throttle_trim.raw, d.throttle_trim.raw);
  for (std::size_t i = 0; i < 3; ++i) cmp(h.surface_trim[i].raw, d.surface_trim[i].raw);
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 10; ++j) cmp(h.kx[i][j].raw, d.kx[i][j].raw);
    for (std::size_t j = 0; j < 4; ++j) {
      cmp(h.kxi[i][j].raw, d.kxi[i][j].raw);
      cmp(h.n[i][j].raw, d.n[i][j].raw);
    }
    cmp(h.xi_max[i].raw, d.xi_max[i].raw);
  }
  cmp(h.surface_max.raw, d.surface_max.raw);
  cmp(h.throttle_min.raw, d.throttle_min.raw);
  cmp(h.throttle_max.raw, d.throttle_max.raw);
  cmp(h.v_cmd_min.raw, d.v_cmd_min.raw);
  cmp(h.v_cmd_max.raw, d.v_cmd_max.raw);
  CHECK(worst <= 1);
  CHECK(h.validate() == fa::ApConfigError::Ok);
}
