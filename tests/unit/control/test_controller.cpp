// VehicleController: composition, configuration errors, lead handling, publication.
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "control/vehicle_controller.hpp"
#include "design/design.hpp"
#include "fixed/host_convert.hpp"
#include "seed.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

using fx::host::to_pos;
using fx::host::to_q;

fc::ControllerConfig config(fc::Law law, fc::RateSource rate, fc::LeadSource lead, int gain_case = 4) {
  design::PhysicalParams p = design::paper_params(gain_case, law, rate);
  p.lead_source = lead;
  p.ref_offset = {0.2, -0.2};
  p.lead_offset = {0.1, -0.1};
  return design::make_controller_config(p);
}

fc::ControllerInput input(std::uint32_t tick, const fc::Reference& ref) {
  fc::ControllerInput in;
  in.tick = tick;
  in.ref = ref.sample(tick);
  in.x = to_pos(3.1);
  in.y = to_pos(0.25);
  in.vx = to_q<16>(1.2);
  in.vy = to_q<16>(0.1);
  in.lead = fc::VehicleState{to_pos(3.25), to_pos(0.12), to_q<16>(1.3), to_q<16>(-0.05), tick};
  return in;
}

fc::Reference paper_reference() {
  fc::Reference r;
  (void)r.configure(design::make_reference(design::ReferenceParams{}, 100));
  return r;
}

}  // namespace

TEST_GROUP(Controller){};

TEST(Controller, FitsTheRamBudget) {
  std::printf("\n  sizeof(VehicleController) = %zu bytes\n", sizeof(fc::VehicleController));
  CHECK(sizeof(fc::VehicleController) <= 256);
}

TEST(Controller, UnconfiguredOutputsNothing) {
  fc::VehicleController c;
  const fc::ControllerOutput o = c.step(fc::ControllerInput{});
  CHECK(o.flags & fc::kUnconfigured);
  CHECK_EQUAL(0, o.v_dot.raw);
  CHECK_EQUAL(0, o.omega.raw);
  CHECK_FALSE(c.configured());
}

TEST(Controller, ValidateReportsEachError) {
  const fc::ControllerConfig ok = config(fc::Law::RateFree, fc::RateSource::Luenberger, fc::LeadSource::Vehicle);
  CHECK(ok.validate() == fc::ConfigError::Ok);
  fc::ControllerConfig c = ok;
  c.law = static_cast<fc::Law>(7);
  CHECK(c.validate() == fc::ConfigError::BadEnum);
  c = ok;
  c.rate_hz = 0;
  CHECK(c.validate() == fc::ConfigError::RateOutOfRange);
  c = ok;
  c.period = fx::Coef{};
  CHECK(c.validate() == fc::ConfigError::BadPeriod);
  c = ok;
  c.transform.v_min = fx::Vel{};
  CHECK(c.validate() == fc::ConfigError::BadLimits);
  c = ok;
  c.transform.c0 = to_q<30>(0.9);
  CHECK(c.validate() == fc::ConfigError::BadDirection);
  c = ok;
  c.luenberger.h = fx::Coef{};
  CHECK(c.validate() == fc::ConfigError::BadLuenberger);
  c = ok;
  c.rate_free.fb = fx::Coef::one();
  CHECK(c.validate() == fc::ConfigError::BadRateFree);
  c = config(fc::Law::LeaderFollower, fc::RateSource::PassiveFilter, fc::LeadSource::Vehicle);
  c.passive.alpha = fx::Coef{};
  CHECK(c.validate() == fc::ConfigError::BadPassive);
  // unused sections are not checked
  c = config(fc::Law::LeaderFollower, fc::RateSource::Measured, fc::LeadSource::Vehicle);
  c.passive.alpha = fx::Coef{};
  c.rate_free.fb = fx::Coef{};
  c.luenberger.h = fx::Coef{};
  CHECK(c.validate() == fc::ConfigError::Ok);
}

TEST(Controller, FailedConfigureKeepsThePreviousOne) {
  fc::VehicleController vc;
  const fc::ControllerConfig good = config(fc::Law::LeaderFollower, fc::RateSource::Measured, fc::LeadSource::Vehicle);
  CHECK(vc.configure(good, {}) == fc::ConfigError::Ok);
  fc::ControllerConfig bad = good;
  bad.law = fc::Law::RateFree;
  bad.rate_free.fb = fx::Coef{};
  CHECK(vc.configure(bad, {}) == fc::ConfigError::BadRateFree);
  CHECK(vc.law() == fc::Law::LeaderFollower);
}

// With measured rates the controller is exactly Eq. (8) on both axes followed by the
// transform: bit-identical to composing the classes by hand.
TEST(Controller, MeasuredLeaderFollowerIsLawPlusTransform) {
  const fc::ControllerConfig cfg = config(fc::Law::LeaderFollower, fc::RateSource::Measured, fc::LeadSource::Vehicle);
  fc::VehicleController vc;
  CHECK(vc.configure(cfg, {}) == fc::ConfigError::Ok);
  const fc::Reference ref = paper_reference();
  const fc::ControllerInput in = input(250, ref);
  const fc::ControllerOutput o = vc.step(in);
  const fc::LeaderFollowerLaw law(cfg.lf);
  const fx::Accel u = law.step(in.ref.axis[0], cfg.ref_offset[0], cfg.lead_offset[0], {in.x, in.vx}, {in.lead.x, in.lead.vx});
  const fx::Accel w = law.step(in.ref.axis[1], cfg.ref_offset[1], cfg.lead_offset[1], {in.y, in.vy}, {in.lead.y, in.lead.vy});
  CHECK(o.u == u);
  CHECK(o.w == w);
  fc::FlatnessTransform tf(cfg.transform);
  const fc::TransformResult tr = tf.step(u, w, in.vx, in.vy);
  CHECK(o.v_dot == tr.v_dot);
  CHECK(o.omega == tr.omega);
  CHECK_EQUAL(tr.flags, o.flags);
  // publication: measured position, the rate used, this tick
  CHECK(o.publish.x == in.x);
  CHECK(o.publish.vy == in.vy);
  CHECK_EQUAL(250u, o.publish.tick);
}

// lead_valid = false is the same as passing the lead's ideal slot (x_r - D_lead, v_r):
// pure reference tracking. A too old broadcast is treated the same way.
TEST(Controller, LeadLossTracksTheLeadsIdealSlot) {
  const fc::ControllerConfig cfg = config(fc::Law::LeaderFollower, fc::RateSource::Measured, fc::LeadSource::Vehicle);
  const fc::Reference ref = paper_reference();
  fc::VehicleController a, b, c;
  CHECK(a.configure(cfg, {}) == fc::ConfigError::Ok);
  CHECK(b.configure(cfg, {}) == fc::ConfigError::Ok);
  CHECK(c.configure(cfg, {}) == fc::ConfigError::Ok);
  fc::ControllerInput in = input(400, ref);
  fc::ControllerInput lost = in;
  lost.lead_valid = false;
  fc::ControllerInput ideal = in;
  const fx::Dist Dl_x = cfg.ref_offset[0] - cfg.lead_offset[0], Dl_y = cfg.ref_offset[1] - cfg.lead_offset[1];
  ideal.lead = fc::VehicleState{in.ref.axis[0].p.plus(-Dl_x), in.ref.axis[1].p.plus(-Dl_y), in.ref.axis[0].v,
                                in.ref.axis[1].v, in.tick};
  fc::ControllerInput stale = in;
  stale.lead.tick = in.tick - cfg.lead_max_age - 1;
  const fc::ControllerOutput ol = a.step(lost), oi = b.step(ideal), os = c.step(stale);
  CHECK(ol.flags & fc::kLeadSubstituted);
  CHECK(os.flags & fc::kLeadSubstituted);
  CHECK_FALSE(oi.flags & fc::kLeadSubstituted);
  CHECK(ol.u == oi.u);
  CHECK(ol.w == oi.w);
  CHECK(os.u == oi.u);
  CHECK(ol.v_dot == oi.v_dot);
  CHECK(ol.omega == oi.omega);
}

// The formation lead (LeadSource::Reference) ignores the broadcast lead input.
TEST(Controller, FormationLeadIgnoresLeadInput) {
  const fc::ControllerConfig cfg = config(fc::Law::LeaderFollower, fc::RateSource::Measured, fc::LeadSource::Reference);
  const fc::Reference ref = paper_reference();
  fc::VehicleController a, b;
  CHECK(a.configure(cfg, {}) == fc::ConfigError::Ok);
  CHECK(b.configure(cfg, {}) == fc::ConfigError::Ok);
  fc::ControllerInput in = input(10, ref), other = in;
  other.lead.x = to_pos(-1000);
  other.lead_valid = false;
  const fc::ControllerOutput oa = a.step(in), ob = b.step(other);
  CHECK(oa.u == ob.u);
  CHECK(oa.w == ob.w);
  CHECK_FALSE(ob.flags & fc::kLeadSubstituted);
}

// Lead extrapolation against the kinematics in long double: p + v T + a T^2 / 2 with
// T = age * period. Roundings: v T once to 2^-33, a T to 2^-17 then (a T) T once to
// 2^-33: |dp| <= 2^-32 + 2^-17 T / 2, |dv| <= 2^-17; period quantisation 2^-31 adds
// |v| age 2^-31.
TEST(Controller, LeadExtrapolationMatchesKinematics) {
  std::mt19937_64 rng(control_test::test_seed("Controller.LeadExtrapolationMatchesKinematics"));
  std::uniform_real_distribution<double> u(-1, 1);
  const fx::Coef period = to_q<30>(0.01);
  for (int i = 0; i < 20000; ++i) {
    const fc::AxisState s{to_pos(1e6 * u(rng)), to_q<16>(200 * u(rng))};
    const fx::Accel a = to_q<16>(20 * u(rng));
    const auto age = static_cast<std::uint32_t>(rng() % 200);
    const fc::AxisState e = fc::VehicleController::extrapolate(s, a, age, period);
    const long double T = age * std::ldexp(static_cast<long double>(period.raw), -30);
    const long double v = fx::host::to_double(s.v), acc = fx::host::to_double(a);
    const long double dp = std::ldexp(static_cast<long double>(e.p.raw - s.p.raw), -32);
    const double tol_p = std::ldexp(1.0, -32) + std::ldexp(1.0, -17) * static_cast<double>(T) / 2 + 1e-15;
    DOUBLES_EQUAL(static_cast<double>(v * T + acc * T * T / 2), static_cast<double>(dp), tol_p);
    DOUBLES_EQUAL(static_cast<double>(v + acc * T), fx::host::to_double(e.v), std::ldexp(1.0, -17) + 1e-15);
  }
  const fc::AxisState s{to_pos(5), to_q<16>(1)};
  const fc::AxisState same = fc::VehicleController::extrapolate(s, to_q<16>(3), 0, period);
  CHECK(same.p == s.p);
  CHECK(same.v == s.v);
}

// Luenberger: the rate used is the observer's prediction, and the observer advances
// with the measured position and the applied input; the lead receives that rate.
TEST(Controller, LuenbergerRateIsThePredictionAndIsPublished) {
  const fc::ControllerConfig cfg = config(fc::Law::LeaderFollower, fc::RateSource::Luenberger, fc::LeadSource::Vehicle);
  const fc::Reference ref = paper_reference();
  fc::ControllerInit init;
  init.obs_p = {to_pos(3.1), to_pos(0.25)};
  init.obs_v = {to_q<16>(0.9), to_q<16>(0.3)};
  fc::VehicleController vc;
  CHECK(vc.configure(cfg, init) == fc::ConfigError::Ok);
  fc::LuenbergerObserver ox, oy;
  ox.reset(init.obs_p[0], init.obs_v[0]);
  oy.reset(init.obs_p[1], init.obs_v[1]);
  for (std::uint32_t k = 0; k < 50; ++k) {
    fc::ControllerInput in = input(k, ref);
    in.vx = to_q<16>(77);  // ignored with an estimator
    const fc::ControllerOutput o = vc.step(in);
    CHECK(o.publish.vx == ox.rate());
    CHECK(o.publish.vy == oy.rate());
    const fx::Accel ue = o.u, we = o.w;
    // (when a limit was active the controller feeds the back-mapped command: resync)
    if ((o.flags & (fc::kAccelLimited | fc::kOmegaLimited)) == 0) {
      ox.update(cfg.luenberger, in.x, ue);
      oy.update(cfg.luenberger, in.y, we);
      CHECK(vc.observer(0).rate_hi().raw == ox.rate_hi().raw);
      CHECK(vc.observer(1).position() == oy.position());
    } else {
      ox = vc.observer(0);
      oy = vc.observer(1);
    }
  }
}

// Passive filter at steady state inside the controller: a vehicle moving exactly on a
// constant-acceleration trajectory, filter started at the discrete steady state, gets
// the exact rate (docs/control.md; bound: c1 quantisation 2^-21 |r| + c2 2^-25 |a| +
// z rounding c1 2^-33 / alpha + 2^-17).
TEST(Controller, PassiveFilterSteadyStateExact) {
  const fc::ControllerConfig cfg = config(fc::Law::LeaderFollower, fc::RateSource::PassiveFilter, fc::LeadSource::Vehicle);
  const double dt = 0.01, x0 = 1e5, v0 = 30, a = 2;
  fc::ControllerInit init;
  // z_{-1}: the state before the first sample x(0)
  const double zm1 = design::passive_steady_z(cfg.passive, x0 - v0 * dt + a * dt * dt / 2, v0 - a * dt, a, dt);
  init.filt_z = {to_pos(zm1), to_pos(0)};
  fc::VehicleController vc;
  CHECK(vc.configure(cfg, init) == fc::ConfigError::Ok);
  fc::Reference r;
  (void)r.configure(design::make_reference(design::ReferenceParams{{0, 0}, {0, 0}, {a, 0}}, 100));
  const double c1 = fx::host::to_double(cfg.passive.c1), al = fx::host::to_double(cfg.passive.alpha);
  for (std::uint32_t k = 0; k < 300; ++k) {
    const double t = k * dt;
    fc::ControllerInput in;
    in.tick = k;
    in.ref = r.sample(k);
    in.x = to_pos(x0 + v0 * t + a * t * t / 2);
    in.lead = fc::VehicleState{in.x, in.y, fx::Vel{}, fx::Vel{}, k};
    const fc::ControllerOutput o = vc.step(in);
    const double v = v0 + a * t, rr = v / c1;
    const double tol = std::ldexp(1.0, -21) * rr + std::ldexp(1.0, -25) * a + c1 * std::ldexp(1.0, -33) / al +
                       std::ldexp(1.0, -17) + c1 * std::ldexp(1.0, -32);
    DOUBLES_EQUAL(v, fx::host::to_double(o.publish.vx), tol);
  }
}
