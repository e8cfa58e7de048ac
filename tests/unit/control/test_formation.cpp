// The paper's five-vehicle formation in one process (design::run_single_process): the
// fixed-point VehicleController per vehicle on the RK4 unicycle converges
// (sim::FormationMetrics: every trailing vehicle within 10 % of its desired distance
// to the end of the run) for each gain case and estimator, commands within limits.
#include <cmath>
#include <cstdio>
#include <random>

#include "design/single_process.hpp"
#include "seed.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

design::SingleRunResult fly(int gain_case, fc::Law law, fc::RateSource rate, double duration,
                            std::vector<design::InitialError> init = {}) {
  design::SingleRunOptions o;
  o.gain_case = gain_case;
  o.law = law;
  o.rate_source = rate;
  o.duration = duration;
  o.initial = std::move(init);
  const design::SingleRunResult r = design::run_single_process(o);
  std::printf("\n  case %d law %d rate %d: converged %s at %.2f TU, min separation %.4f DU, max |vdot| %.3f, max |omega| %.3f",
              gain_case, static_cast<int>(law), static_cast<int>(rate), r.converged() ? "yes" : "NO",
              r.converged() ? *r.convergence_time : -1.0, r.min_separation, r.max_abs_vdot, r.max_abs_omega);
  return r;
}

void check_converged(const design::SingleRunResult& r, double by, double min_sep = 0.08) {
  CHECK(r.converged());
  CHECK(*r.convergence_time < by);
  // every sample within the limits (the clamp is in the firmware; this checks it held)
  CHECK(r.max_abs_vdot <= r.a_max + 1e-12);
  CHECK(r.max_abs_omega <= r.omega_max + 1e-12);
  // no collision: the initial condition sets the minimum (0.085 DU, by construction
  // of default_initial_errors); convergence must not bring vehicles closer than min_sep
  CHECK(r.min_separation > min_sep);
  CHECK(r.final_worst_relative_error < 0.02);
}

}  // namespace

TEST_GROUP(Formation){};

TEST(Formation, FourGainCasesWithMeasuredRates) {
  for (int c = 1; c <= 4; ++c) check_converged(fly(c, fc::Law::LeaderFollower, fc::RateSource::Measured, 10), 4.0);
}

TEST(Formation, PassiveFilterCase4) {
  check_converged(fly(4, fc::Law::LeaderFollower, fc::RateSource::PassiveFilter, 10), 4.0);
}

TEST(Formation, LuenbergerCase4WithInitialRateErrors) {
  std::mt19937_64 rng(control_test::test_seed("Formation.LuenbergerCase4WithInitialRateErrors"));
  std::normal_distribution<double> n(0, 0.05);
  std::vector<design::InitialError> init = design::default_initial_errors();
  for (auto& e : init) e.rate_estimate = {n(rng), n(rng)};
  // Random estimator errors make the transient oscillatory (paper Sec. VI.A.2): required
  // are convergence, the limits, and no contact (separation > 0.02 DU).
  check_converged(fly(4, fc::Law::LeaderFollower, fc::RateSource::Luenberger, 10, init), 6.0, 0.02);
}

TEST(Formation, PassiveFilterWithPhiErrors) {
  // the paper's experiment: phi(0) perturbed (variance 0.1), k = 50 -> z error (tau/k) dphi
  std::mt19937_64 rng(control_test::test_seed("Formation.PassiveFilterWithPhiErrors"));
  std::normal_distribution<double> n(0, std::sqrt(0.1));
  std::vector<design::InitialError> init = design::default_initial_errors();
  for (auto& e : init) e.phi = {n(rng), n(rng)};
  // With tau = 20, k = 50 a phi error of 0.3 is a rate error tau^2/k * 0.3 = 2.4 DU/TU:
  // the paths may cross during the transient (the paper sees crossing paths at k = 5);
  // required: convergence, limits held, no contact (separation > 0.02 DU).
  check_converged(fly(4, fc::Law::LeaderFollower, fc::RateSource::PassiveFilter, 10, init), 8.0, 0.02);
}

TEST(Formation, RateFreeWithPassiveFilter) {
  check_converged(fly(4, fc::Law::RateFree, fc::RateSource::PassiveFilter, 30), 15.0);
}

// A formation without any initial error stays in formation from the start (the
// fixed-point reference, law and transform are consistent at steady state).
TEST(Formation, NoInitialErrorStaysInFormation) {
  std::vector<design::InitialError> zero(5);
  const design::SingleRunResult r = fly(4, fc::Law::LeaderFollower, fc::RateSource::Measured, 10, zero);
  CHECK(r.converged());
  DOUBLES_EQUAL(0.0, *r.convergence_time, 0.0);
  CHECK(r.final_worst_relative_error < 1e-3);
  CHECK_EQUAL(0, r.accel_limited_steps);
}
