// Loading a valid scenario: values, defaults, derived quantities, the portable RNG.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <string>

#include "scenario/scenario.hpp"

namespace {

const char* const kMinimal = R"(name = "t"
[sim]
duration = 2.0
[law]
case = 1
kp = 2.0
kv = 3.0
[limits]
a_max = 1.2
omega_max_deg = 90
[[vehicles]]
id = 1
lead = "reference"
slot = [0.0, 0.0]
initial = { x = 0.0, y = 0.0, psi_deg = 0.0, v = 0.5 }
[[vehicles]]
id = 2
lead = 1
slot = [-0.1, 0.1]
initial = { x = -0.1, y = 0.1, psi_deg = 90.0, v = 0.5 }
)";

}  // namespace

TEST_GROUP(ScenarioLoad){};

TEST(ScenarioLoad, MinimalFileGetsDocumentedDefaults) {
  const auto s = scenario::load_string(kMinimal, "t.toml");
  STRCMP_EQUAL("t", s.name.c_str());
  CHECK(s.plant == scenario::Plant::unicycle);
  DOUBLES_EQUAL(2.0, s.sim.duration, 0);
  CHECK(s.sim.mode == scenario::Mode::lockstep);
  LONGS_EQUAL(100, s.sim.control_rate_hz);
  LONGS_EQUAL(4, s.sim.world_substeps);
  LONGS_EQUAL(200, s.sim.ticks());
  CHECK(s.law.type == scenario::LawType::leader_follower);
  LONGS_EQUAL(1, s.law.gain_case);
  CHECK(s.estimator.type == scenario::EstimatorType::measured);
  DOUBLES_EQUAL(1.2, s.limits.a_max, 0);
  DOUBLES_EQUAL(M_PI / 2, s.limits.omega_max, 1e-15);
  DOUBLES_EQUAL(0.05, s.limits.v_min, 0);
  STRCMP_EQUAL("vcan0", s.bus.formation.c_str());
  STRCMP_EQUAL("vcan1", s.bus.io.c_str());
  DOUBLES_EQUAL(0.10, s.metrics.tolerance, 0);
  // Paper reference by default: x_r = t^2/2 + 0.5 t.
  DOUBLES_EQUAL(2.0 + 1.0, s.reference.position(2.0).x, 1e-15);
  DOUBLES_EQUAL(0.0, s.reference.position(2.0).y, 0);
  LONGS_EQUAL(2, s.vehicles.size());
  CHECK(!s.vehicles[0].lead.has_value());
  LONGS_EQUAL(1, *s.vehicles[1].lead);
  DOUBLES_EQUAL(M_PI / 2, s.vehicles[1].initial.psi, 1e-15);
  // Vehicles without `gains` inherit the [law] gains.
  DOUBLES_EQUAL(2.0, s.vehicles[1].gains.kp, 0);
  DOUBLES_EQUAL(3.0, s.vehicles[1].gains.kv, 0);
  DOUBLES_EQUAL(0.0, s.vehicles[1].gains.cp, 0);
}

TEST(ScenarioLoad, NameDefaultsToTheFileStem) {
  std::string text = kMinimal;
  text.erase(0, text.find('\n') + 1);
  const auto s = scenario::load_string(text, "some/dir/my-run.toml");
  STRCMP_EQUAL("my-run", s.name.c_str());
}

TEST(ScenarioLoad, DerivedLeadIndicesAndSeparations) {
  const auto s = scenario::load_string(kMinimal, "t.toml");
  const auto lead = s.lead_indices();
  LONGS_EQUAL(-1, lead[0]);
  LONGS_EQUAL(0, lead[1]);
  const auto d = s.desired_separations();
  DOUBLES_EQUAL(0.0, d[0], 0);
  DOUBLES_EQUAL(std::sqrt(0.02), d[1], 1e-15);
  CHECK(!s.index_of(3).has_value());
  LONGS_EQUAL(1, *s.index_of(2));
}

TEST(ScenarioLoad, PerVehicleGainsOverrideOnlyTheKeysTheyName) {
  std::string text = kMinimal;
  text += "gains = { kv = 5.0 }\n";
  const auto s = scenario::load_string(text, "t.toml");
  DOUBLES_EQUAL(2.0, s.vehicles[1].gains.kp, 0);
  DOUBLES_EQUAL(5.0, s.vehicles[1].gains.kv, 0);
  DOUBLES_EQUAL(3.0, s.vehicles[0].gains.kv, 0);
}

TEST(ScenarioLoad, FaultsWithDefaults) {
  std::string text = kMinimal;
  text += "[[faults]]\ntype = \"kill\"\nvehicle = 2\nat = 1.5\n"
          "[[faults]]\ntype = \"drop\"\nprobability = 0.25\n"
          "[[faults]]\ntype = \"mute\"\nvehicle = 1\nfrom = 0.5\n"
          "[[faults]]\ntype = \"delay\"\nbus = \"io\"\nperiods = 3\nfrom = 0.5\nto = 1.0\n";
  const auto s = scenario::load_string(text, "t.toml");
  LONGS_EQUAL(4, s.faults.size());
  CHECK(s.faults[0].type == scenario::FaultType::kill);
  DOUBLES_EQUAL(1.5, *s.kill_time(2), 0);
  CHECK(!s.kill_time(1).has_value());
  CHECK(s.faults[1].bus == scenario::Bus::formation);
  DOUBLES_EQUAL(0.25, s.faults[1].probability, 0);
  DOUBLES_EQUAL(0.0, s.faults[1].from, 0);
  DOUBLES_EQUAL(2.0, s.faults[1].to, 0);  // default: the whole run
  DOUBLES_EQUAL(2.0, s.faults[2].to, 0);
  CHECK(s.faults[3].bus == scenario::Bus::io);
  LONGS_EQUAL(3, s.faults[3].periods);
}

TEST(ScenarioLoad, IntegersAreAcceptedWhereNumbersAreExpected) {
  std::string text = kMinimal;
  text.replace(text.find("duration = 2.0"), 14, "duration = 3");
  const auto s = scenario::load_string(text, "t.toml");
  DOUBLES_EQUAL(3.0, s.sim.duration, 0);
}

TEST_GROUP(NormalRng){};

TEST(NormalRng, SameSeedSameSequenceDifferentSeedDifferent) {
  scenario::NormalRng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    DOUBLES_EQUAL(x, b.normal(), 0);
    CHECK(x != c.normal());
  }
}

TEST(NormalRng, MomentsMatchAStandardNormal) {
  // n = 200000 samples: the sample mean has sd 1/sqrt(n) = 0.0022, the sample variance
  // sd sqrt(2/n) = 0.0032. Bounds at 5 sd cannot be met by a wrong distribution (e.g. a
  // uniform with variance 1/12 or a missing Box-Muller factor) yet fail a right one with
  // probability < 1e-6.
  const std::uint64_t seed = 20261213;
  std::printf("NormalRng seed %llu\n", static_cast<unsigned long long>(seed));
  scenario::NormalRng r(seed);
  const int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  DOUBLES_EQUAL(0.0, mean, 5 * 0.0022);
  DOUBLES_EQUAL(1.0, var, 5 * 0.0032);
}

TEST(NormalRng, EstimatorPerturbationIsPerVehicleAndScaledByTheVariance) {
  std::string text = kMinimal;
  text.replace(text.find("[limits]"), 8,
               "[estimator]\ntype = \"passive\"\ntau = 20\nk = 50\ninit_variance = 0.25\ninit_seed = 9\n[limits]");
  const auto s = scenario::load_string(text, "t.toml");
  const auto p1 = scenario::estimator_perturbation(s, 1);
  const auto p1b = scenario::estimator_perturbation(s, 1);
  const auto p2 = scenario::estimator_perturbation(s, 2);
  DOUBLES_EQUAL(p1.x, p1b.x, 0);
  DOUBLES_EQUAL(p1.y, p1b.y, 0);
  CHECK(p1.x != p2.x);
  // The same draws as NormalRng scaled by sqrt(0.25).
  scenario::NormalRng r(9 * 0x100000001B3ull + 1);
  DOUBLES_EQUAL(0.5 * r.normal(), p1.x, 1e-15);
  const auto m = scenario::load_string(kMinimal, "t.toml");
  DOUBLES_EQUAL(0.0, scenario::estimator_perturbation(m, 1).x, 0);
}
