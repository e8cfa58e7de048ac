// The paper's UAV case in one process (host_sim/design/uav_formation.hpp): the shipped
// scenario host_sim/scenarios/uav-formation.toml loads, its loader reports errors with
// file, line, column and key, and the five-aircraft closed loop (firmware formation law
// + firmware autopilot + the aircraft) converges with separation and altitude inside
// stated bounds, on the nonlinear and on the linear plant.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <cmath>
#include <cstdio>
#include <string>

#include "design/uav_formation.hpp"
#include "scenario/scenario.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

namespace {

const std::string kFile = std::string(FORMATION_SCENARIO_DIR) + "/uav-formation.toml";

std::string error_of(const std::string& text) {
  try {
    static_cast<void>(scenario::load_uav_string(text, "x.toml"));
  } catch (const scenario::ScenarioError& e) {
    return e.what();
  }
  return "no error";
}

const char* kMinimal = R"(plant = "aerosonde"
[sim]
duration = 10.0
[[vehicles]]
id = 1
slot = [0.0, 0.0]
)";

void report(const char* what, const design::UavFormationResult& r) {
  std::printf("\n  %s: converged %.1f s, min separation %.1f m at %.1f s, altitude +-%.3f m (+-%.3f m after 10 s), "
              "max |de| %.3f |da| %.3f |dr| %.3f |dt| %.3f, bank %.1f deg",
              what, r.converged() ? *r.convergence_time : -1.0, r.min_separation, r.min_separation_time, r.alt_dev_max,
              r.alt_dev_after_10s, r.max_control_dev[0], r.max_control_dev[1], r.max_control_dev[2],
              r.max_control_dev[3], r.max_bank * 57.29577951308232);
}

// Bounds the closed loop is held to (docs/uav.md, "Closed loop"): the desired pair
// distance is 100 sqrt(2) = 141.4 m; the paper reports 137 m minimum and +-0.2 m of
// altitude. Ours: separation never below 135 m; altitude within +-0.3 m over the whole
// run (the first seconds include the start from off-trim speeds) and +-0.2 m after 10 s;
// no control saturated; converged (10 % band) within 60 s and to 1 % at the end.
constexpr double kMinSeparation = 135.0;
constexpr double kAltitudeBand = 0.3, kAltitudeBandAfter10s = 0.2;

void check_bounds(const design::UavFormationResult& r) {
  CHECK(r.converged());
  CHECK(*r.convergence_time < 60.0);
  CHECK(r.final_worst_relative_error < 0.01);
  CHECK(r.min_separation >= kMinSeparation);
  CHECK(r.alt_dev_max <= kAltitudeBand);
  CHECK(r.alt_dev_after_10s <= kAltitudeBandAfter10s);
  CHECK(r.surface_saturated_steps == 0);
}

}  // namespace

TEST_GROUP(UavScenario){};

TEST(UavScenario, ShippedScenarioLoads) {
  const scenario::UavScenario s = scenario::load_uav_file(kFile);
  CHECK(!s.linear);
  LONGS_EQUAL(5, static_cast<long>(s.vehicles.size()));
  DOUBLES_EQUAL(25.0, s.trim_speed, 0);
  // the paper's geometry: 100 m in x and y, two platoons from V1
  DOUBLES_EQUAL(-100.0, s.vehicles[1].slot.x, 0);
  DOUBLES_EQUAL(100.0, s.vehicles[1].slot.y, 0);
  CHECK(!s.vehicles[0].lead);
  LONGS_EQUAL(1, *s.vehicles[1].lead);
  LONGS_EQUAL(2, *s.vehicles[2].lead);
  LONGS_EQUAL(1, *s.vehicles[3].lead);
  LONGS_EQUAL(4, *s.vehicles[4].lead);
}

TEST(UavScenario, TheGroundLoaderPointsToTheUavOne) {
  try {
    static_cast<void>(scenario::load_file(kFile));
    FAIL("loaded an aircraft scenario as ground vehicles");
  } catch (const scenario::ScenarioError& e) {
    STRCMP_EQUAL("plant", e.key().c_str());
    CHECK(std::string(e.what()).find("formation-uav") != std::string::npos);
    CHECK(e.pos().line > 0);
  }
}

TEST(UavScenario, ErrorsNameFileLineAndKey) {
  CHECK(error_of(kMinimal) == "no error");
  STRCMP_EQUAL("x.toml:1:9: plant: unknown value \"cessna\" (expected one of \"aerosonde\", \"aerosonde-linear\")",
               error_of(std::string(kMinimal).replace(9, 9, "cessna")).c_str());
  STRCMP_EQUAL("x.toml:3:12: sim.duration: must be in [0, 100000], got -1",
               error_of(std::string(kMinimal).replace(std::string(kMinimal).find("10.0"), 4, "-1")).c_str());
  CHECK(error_of(std::string(kMinimal) + "lead = 7\n").find("vehicles[0].lead: unknown vehicle id 7") !=
        std::string::npos);
  CHECK(error_of(std::string(kMinimal) + "spead = 7\n").find("x.toml:7:1: vehicles[0].spead: unknown key") !=
        std::string::npos);
  CHECK(error_of("plant = \"aerosonde\"\n[sim]\nduration = 1.0\n").find("vehicles: required key is missing") !=
        std::string::npos);
  CHECK(error_of(std::string(kMinimal) + "[[vehicles]]\nid = 1\nslot = [1.0, 1.0]\n").find("duplicate vehicle id 1") !=
        std::string::npos);
  CHECK(error_of(std::string(kMinimal) + "lead = 1\n").find("cannot lead itself") != std::string::npos);
  CHECK(error_of(std::string(kMinimal) + "[aircraft]\nwind = [20.0, 0.0]\n").find("x.toml:8:8: aircraft.wind: must be at most 10 m/s") !=
        std::string::npos);
}

TEST_GROUP(UavFormation){};

TEST(UavFormation, NonlinearAircraftConvergeInsideTheBounds) {
  design::UavFormationOptions o = design::uav_options(scenario::load_uav_file(kFile));
  o.trace_every = 0;
  const design::UavFormationResult r = design::run_uav_formation(o);
  report("nonlinear", r);
  check_bounds(r);
}

TEST(UavFormation, LinearPlantConvergesInsideTheBounds) {
  design::UavFormationOptions o = design::uav_options(scenario::load_uav_file(kFile));
  o.plant = design::AircraftPlant::Linear;
  o.trace_every = 0;
  const design::UavFormationResult r = design::run_uav_formation(o);
  report("linear", r);
  check_bounds(r);
}

TEST(UavFormation, FixedAndDoubleAutopilotFlyTheSameFormation) {
  design::UavFormationOptions o = design::uav_options(scenario::load_uav_file(kFile));
  o.duration = 60;
  o.trace_every = 1.0;
  const design::UavFormationResult f = design::run_uav_formation(o);
  o.double_autopilot = true;
  const design::UavFormationResult d = design::run_uav_formation(o);
  CHECK(f.trace.size() == d.trace.size());
  double worst = 0;
  for (std::size_t i = 0; i < f.trace.size(); ++i) {
    worst = std::max({worst, std::fabs(f.trace[i].north - d.trace[i].north), std::fabs(f.trace[i].east - d.trace[i].east),
                      std::fabs(f.trace[i].h - d.trace[i].h)});
  }
  std::printf("\n  fixed vs double autopilot in the formation, 60 s: worst position difference %.2e m\n", worst);
  CHECK(worst < 0.05);
}

TEST(UavFormation, SteadyWindIsRejected) {
  // 5 m/s from the west (blowing east): the output integrators make the ground track,
  // not the heading, follow the formation's commands.
  design::UavFormationOptions o = design::uav_options(scenario::load_uav_file(kFile));
  o.wind = {0, 5};
  o.trace_every = 0;
  const design::UavFormationResult r = design::run_uav_formation(o);
  report("5 m/s cross wind", r);
  CHECK(r.converged());
  CHECK(r.final_worst_relative_error < 0.01);
  CHECK(r.min_separation >= kMinSeparation);
}
