// libFuzzer target: the scenario loader (host_sim/scenario) on arbitrary text, seeded
// with the shipped scenarios (tests/fuzz/corpus/scenario) and a dictionary of the
// schema's keys (scenario.dict).
// Invariants (besides no crash, no UB, no leak under ASan + UBSan):
//  - load_string() returns a scenario or throws scenario::ScenarioError, nothing else
//    (std::bad_alloc aside); the error's text starts with the file name it was given;
//  - an accepted scenario keeps what the loader promises (scenario.hpp, docs/simulator.md):
//    1..32 vehicles with unique ids in 1..63, leads that exist and form no cycle, a
//    control rate in [1, 10000] and at most 1e8 periods, finite durations;
//  - the node configuration of every vehicle of an accepted scenario is either built or
//    refused with std::invalid_argument (the builder's documented error), nothing else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <set>
#include <stdexcept>
#include <string>

#include "fuzz_common.hpp"
#include "scenario/scenario.hpp"
#include "vehicle/node_config_builder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  scenario::Scenario s;
  try {
    s = scenario::load_string(text, "fuzz.toml");
  } catch (const scenario::ScenarioError& e) {
    FUZZ_CHECK(std::string(e.what()).rfind("fuzz.toml", 0) == 0);
    FUZZ_CHECK(e.file() == "fuzz.toml");
    return 0;
  } catch (const std::bad_alloc&) {
    return 0;
  }
  FUZZ_CHECK(!s.vehicles.empty() && s.vehicles.size() <= static_cast<std::size_t>(scenario::kMaxVehicles));
  std::set<int> ids;
  for (const scenario::Vehicle& v : s.vehicles) {
    FUZZ_CHECK(v.id >= 1 && v.id <= scenario::kMaxVehicleId);
    FUZZ_CHECK(ids.insert(v.id).second);
  }
  const std::vector<int> leads = s.lead_indices();
  FUZZ_CHECK(leads.size() == s.vehicles.size());
  for (std::size_t i = 0; i < leads.size(); ++i) {
    // follow the leads: the reference (-1) within n hops, or it is a cycle
    int at = static_cast<int>(i);
    std::size_t hops = 0;
    while (at >= 0 && hops <= leads.size()) {
      FUZZ_CHECK(static_cast<std::size_t>(at) < leads.size());
      at = leads[static_cast<std::size_t>(at)];
      ++hops;
    }
    FUZZ_CHECK(at == -1);
  }
  FUZZ_CHECK(s.sim.control_rate_hz >= 1 && s.sim.control_rate_hz <= 10000);
  FUZZ_CHECK(std::isfinite(s.sim.duration) && s.sim.duration > 0);
  FUZZ_CHECK(s.sim.ticks() >= 0 && s.sim.ticks() <= 100'000'000);
  for (double d : s.desired_separations()) FUZZ_CHECK(std::isfinite(d));
  for (const scenario::Vehicle& v : s.vehicles) {
    try {
      const fnode::NodeConfig c = vehicle::make_node_config(s, v.id);
      FUZZ_CHECK(c.validate() == fnode::NodeConfigError::ok);
      FUZZ_CHECK(c.id == v.id);
    } catch (const std::invalid_argument&) {
      // a design the fixed-point formats cannot hold: refused with a message
    }
  }
  return 0;
}
