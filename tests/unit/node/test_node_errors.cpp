// The node's own error paths, each counted or flagged where docs/node.md says: a receive
// overrun, an actuator that saturates (accepted, flagged) or fails (counted), missed
// ticks (counted, sync_lost). Written for survivors of the mutation campaign
// (docs/reliability.md).
#include <CppUTest/TestHarness.h>

#include "node_harness.hpp"

namespace {

fnode::NodeConfig chain_v3() {
  const scenario::Scenario s = nodetest::chain_scenario();
  return vehicle::make_node_config(s, 3);
}

class ScriptedActuator final : public hal::Actuator {
 public:
  hal::ActuatorStatus status{hal::ActuatorStatus::ok};
  hal::ActuatorStatus command(const hal::ActuatorCommand&) noexcept override { return status; }
};

}  // namespace

TEST_GROUP(NodeErrors){};

// A receive queue that overflowed: the port reports overrun once, the node counts it
// (rx_overruns) and goes on with the frames queued.
TEST(NodeErrors, ReceiveOverrunIsCounted) {
  const fnode::NodeConfig c = chain_v3();
  hal::fake::FakeBus<2, 8> bus;  // 8-frame RX queue
  sim::UnicycleState plant{0, 0, 0, 1.0};
  nodetest::PlantSensor sensor;
  sensor.plant = &plant;
  nodetest::RecordingActuator act;
  fnode::VehicleNode node(c, bus.port(0), sensor, act);
  proto::Sync sy;
  for (int i = 0; i < 12; ++i) {  // 4 lost
    sy.tick = static_cast<std::uint32_t>(i);
    CHECK(bus.inject(proto::encode(sy).frame) == hal::CanStatus::ok);
  }
  bus.step();
  node.step(hal::Tick{0, 0, 0});
  UNSIGNED_LONGS_EQUAL(1, node.counters().rx_overruns);
  UNSIGNED_LONGS_EQUAL(8, node.counters().rx_frames);
  UNSIGNED_LONGS_EQUAL(9, node.last().frames_taken);  // the overrun report takes a slot
  UNSIGNED_LONGS_EQUAL(0, node.counters().rx_errors);
}

// saturated: the drive took the command, clipped (a limit, not a failure); busy and
// fault: a failure per period.
TEST(NodeErrors, SaturatedActuatorIsLimitedNotFailed) {
  const fnode::NodeConfig c = chain_v3();
  hal::fake::FakeBus<2> bus;
  sim::UnicycleState plant{-0.17, 0.21, 0.0, 0.5};
  nodetest::PlantSensor sensor;
  sensor.plant = &plant;
  ScriptedActuator act;
  fnode::VehicleNode node(c, bus.port(0), sensor, act);
  std::uint32_t k = 0;
  for (; k < 5; ++k) {
    sensor.tick = k;
    node.step(hal::Tick{k, 0, 0});
  }
  CHECK(node.last().law_ran);
  UNSIGNED_LONGS_EQUAL(0, node.counters().actuator_failures);
  act.status = hal::ActuatorStatus::saturated;
  for (; k < 8; ++k) {
    sensor.tick = k;
    node.step(hal::Tick{k, 0, 0});
    CHECK((node.last().faults & proto::fault::actuator_limited) != 0);
  }
  UNSIGNED_LONGS_EQUAL(0, node.counters().actuator_failures);
  act.status = hal::ActuatorStatus::busy;
  sensor.tick = k;
  node.step(hal::Tick{k++, 0, 0});
  act.status = hal::ActuatorStatus::fault;
  sensor.tick = k;
  node.step(hal::Tick{k++, 0, 0});
  UNSIGNED_LONGS_EQUAL(2, node.counters().actuator_failures);
}

// Missed periods (a late caller or lost SYNC frames): summed in ticks_missed and flagged
// as sync_lost in that period only, one missed tick included.
TEST(NodeErrors, MissedTicksAreCountedAndFlagged) {
  const fnode::NodeConfig c = chain_v3();
  hal::fake::FakeBus<2> bus;
  sim::UnicycleState plant{-0.17, 0.21, 0.0, 0.5};
  nodetest::PlantSensor sensor;
  sensor.plant = &plant;
  nodetest::RecordingActuator act;
  fnode::VehicleNode node(c, bus.port(0), sensor, act);
  node.step(hal::Tick{0, 0, 0});
  CHECK((node.last().faults & proto::fault::sync_lost) == 0);
  node.step(hal::Tick{2, 0, 1});  // one missed
  CHECK((node.last().faults & proto::fault::sync_lost) != 0);
  UNSIGNED_LONGS_EQUAL(1, node.counters().ticks_missed);
  node.step(hal::Tick{3, 0, 0});
  CHECK((node.last().faults & proto::fault::sync_lost) == 0);
  node.step(hal::Tick{7, 0, 3});
  CHECK((node.last().faults & proto::fault::sync_lost) != 0);
  UNSIGNED_LONGS_EQUAL(4, node.counters().ticks_missed);
}
