// The batch runner's aircraft path (issue 11, docs/uav.md "Batch runner"): formation-batch
// on an aircraft scenario (plant = "aerosonde" | "aerosonde-linear") flies a Monte Carlo
// over initial spreads, each run the five firmware nodes with their autopilots on
// in-memory CAN buses in lockstep (design::run_uav_lockstep: the multi-process demo's
// frames and periods), run r's spread drawn by design::uav_spread from seed0 + r, so run
// r equals `formation-uav --over-can --monte-carlo` run r of the same seed0 exactly.
// Kept apart from the ground path (run.hpp, world_core.hpp): batch_main.cpp only asks
// is_uav_scenario() and hands the files over.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "design/uav_link.hpp"
#include "scenario/scenario.hpp"

namespace batch {

/// True when `file` parses as TOML with a top-level plant = "aerosonde" or
/// "aerosonde-linear" (false otherwise: the ground loader then reports what is wrong).
bool is_uav_scenario(const std::string& file);

inline constexpr std::uint64_t uav_default_seed = 20261218;

struct UavRunResult {
  std::string scenario;
  std::size_t run{0};
  std::uint64_t seed{0};
  design::UavFormationResult r;
};

/// Run `run` of scenario `s` with spread seed `seed` (max_duration > 0: override, s).
UavRunResult run_uav(const scenario::UavScenario& s, std::size_t run, std::uint64_t seed, double max_duration = 0);

/// One JSON object on one line, stable key order.
std::string to_json(const UavRunResult& r);

struct UavBatchOptions {
  std::size_t runs{1};
  std::optional<std::uint64_t> seed0;  ///< none: uav_default_seed
  unsigned threads{0};                 ///< 0: all cores
  std::string out_path;                ///< empty: stdout
  bool quiet{false};
  double max_duration{0};              ///< s; 0: the scenario's
};

/// formation-batch on aircraft scenarios: JSON lines in scenario-major, run-minor order
/// (identical for any thread count), a summary per scenario on stderr. Returns the exit
/// status: 0 done, 2 bad input.
int uav_batch_main(const std::vector<std::string>& files, const UavBatchOptions& o);

}  // namespace batch
