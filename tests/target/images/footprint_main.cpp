// Footprint image: the controller as a node links it (slot trajectory + VehicleController
// with every law and rate source reachable, chosen at run time), and nothing else but
// the BSP. Its size minus that of fail_selftest (the BSP alone) is the flash and RAM
// the control core costs on this CPU (docs/performance.md). Also runs one period.
#include <cstdint>

#include "control/slot.hpp"
#include "control/vehicle_controller.hpp"
#include "golden/ops_control.hpp"
#include "target.hpp"

namespace {
// Run-time choices, so the linker cannot drop any law or rate source.
volatile std::uint32_t g_law = 0;
volatile std::uint32_t g_rate_source = 1;
volatile std::uint32_t g_tick = 100;
volatile std::int32_t g_sink = 0;
fc::SlotTrajectory g_slot;
fc::VehicleController g_controller;
}  // namespace

int main() {
  const auto law = static_cast<fc::Law>(g_law);
  const auto rate_source = static_cast<fc::RateSource>(g_rate_source);
  const fc::ControllerConfig cfg = golden::control::controller_config(law, rate_source, true);
  TARGET_CHECK(g_slot.configure(golden::control::kReference, cfg.ref_offset) == fc::ReferenceError::Ok);
  TARGET_CHECK(g_controller.configure(cfg, golden::control::controller_init()) == fc::ConfigError::Ok);
  fc::ControllerInput in{};
  in.tick = g_tick;
  in.slot = g_slot.sample(in.tick);
  in.x = golden::control::kFollowerX0;
  in.y = golden::control::kFollowerY0;
  const fc::ControllerOutput out = g_controller.step(in);
  TARGET_CHECK((out.flags & fc::kUnconfigured) == 0);
  g_sink = out.v_dot.raw;
  target::write("footprint: one period ran, sizeof(VehicleController) ");
  target::write_u(sizeof(fc::VehicleController));
  target::write(", sizeof(SlotTrajectory) ");
  target::write_u(sizeof(fc::SlotTrajectory));
  target::write("\n");
  return target::failures() == 0 ? 0 : 1;
}
