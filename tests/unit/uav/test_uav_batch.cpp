// The batch runner's aircraft path (host_sim/batch/uav_batch.hpp): a run is the firmware
// nodes over in-memory CAN on design::uav_spread(seed), so it equals formation-uav
// --over-can for the same seed exactly, and the single-process model formation-uav
// within the bound of test_uav_link; the spread is a function of the seed alone.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <cmath>
#include <cstdio>

#include "batch/uav_batch.hpp"

// CppUTest last: its leak-detector macros must not see the standard headers.
#include <CppUTest/TestHarness.h>

#ifndef FORMATION_SCENARIO_DIR
#error "FORMATION_SCENARIO_DIR must name host_sim/scenarios"
#endif

TEST_GROUP(UavBatch){};

TEST(UavBatch, RecognisesAircraftScenarios) {
  CHECK(batch::is_uav_scenario(FORMATION_SCENARIO_DIR "/uav-formation.toml"));
  CHECK_FALSE(batch::is_uav_scenario(FORMATION_SCENARIO_DIR "/default.toml"));
  CHECK_FALSE(batch::is_uav_scenario(FORMATION_SCENARIO_DIR "/no-such-file.toml"));
}

TEST(UavBatch, TheSpreadIsAFunctionOfTheSeed) {
  const design::UavFormationOptions base;
  const auto a = design::uav_spread(base, 7), b = design::uav_spread(base, 7), c = design::uav_spread(base, 8);
  LONGS_EQUAL(5, a.vehicles.size());
  bool differs = false;
  for (std::size_t i = 0; i < 5; ++i) {
    DOUBLES_EQUAL(a.vehicles[i].pos_error[0], b.vehicles[i].pos_error[0], 0);
    DOUBLES_EQUAL(a.vehicles[i].heading, b.vehicles[i].heading, 0);
    CHECK(std::hypot(a.vehicles[i].pos_error[0], a.vehicles[i].pos_error[1]) <= 50);
    CHECK(std::fabs(a.vehicles[i].speed - 25) <= 2);
    differs = differs || a.vehicles[i].pos_error[0] != c.vehicles[i].pos_error[0];
  }
  CHECK(differs);
}

TEST(UavBatch, ARunEqualsTheOverCanModelAndFollowsTheSingleProcessOne) {
  const scenario::UavScenario s = scenario::load_uav_file(FORMATION_SCENARIO_DIR "/uav-formation.toml");
  for (std::size_t run = 0; run < 2; ++run) {
    const std::uint64_t seed = batch::uav_default_seed + run;
    const batch::UavRunResult b = batch::run_uav(s, run, seed, 60);
    design::UavFormationOptions o = design::uav_options(s);
    o.duration = 60;
    const design::UavFormationOptions spread = design::uav_spread(o, seed);
    const design::UavFormationResult over_can = design::run_uav_lockstep(spread);
    const design::UavFormationResult single = design::run_uav_formation(spread);
    CHECK(b.r.converged() == over_can.converged());
    DOUBLES_EQUAL(*over_can.convergence_time, *b.r.convergence_time, 0);
    DOUBLES_EQUAL(over_can.min_separation, b.r.min_separation, 0);
    DOUBLES_EQUAL(over_can.alt_dev_max, b.r.alt_dev_max, 0);
    std::printf("\nrun %zu (seed %llu): converged %.2f / %.2f s, min separation %.3f / %.3f m, altitude %.4f / %.4f m "
                "(batch / single process)\n",
                run, static_cast<unsigned long long>(seed), *b.r.convergence_time, single.convergence_time.value_or(-1),
                b.r.min_separation, single.min_separation, b.r.alt_dev_max, single.alt_dev_max);
    CHECK(single.converged());
    DOUBLES_EQUAL(*single.convergence_time, *b.r.convergence_time, 0.1);
    DOUBLES_EQUAL(single.min_separation, b.r.min_separation, 0.1);
    DOUBLES_EQUAL(single.alt_dev_max, b.r.alt_dev_max, 0.005);
    CHECK(batch::to_json(b).find("\"converged\":true") != std::string::npos);
  }
}
