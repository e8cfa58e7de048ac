// One formation vehicle as a Linux process on a SocketCAN interface (vcan0, can0, ...):
// the same fnode::VehicleNode as on the MCU, on hal::SocketCanPort, one control period
// per hal::LinuxPeriodicTick (timerfd), a parked stand-in sensor and a logging actuator.
// Runs --periods periods (0 = until killed) and prints the node's counters.
//
//   formation-example-host vcan0 --periods 300
#include <cstdint>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "hal/actuator.hpp"
#include "hal/linux/linux_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "hal/position_sensor.hpp"
#include "node/vehicle_node.hpp"
#include "node_config.hpp"

namespace {

// Stand-in sensor: parked at the origin, a fresh sample every period. A vehicle reads
// its odometry / GNSS here (non-blocking: buffer samples where they arrive).
class ParkedSensor final : public hal::PositionSensor {
 public:
  void set_tick(std::uint32_t t) noexcept { tick_ = t; }
  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    out = hal::PositionSample{};
    out.velocity_valid = true;
    out.tick = tick_;
    return hal::SensorStatus::ok;
  }

 private:
  std::uint32_t tick_{0};
};

// Stand-in actuator: keeps the last command. A vehicle hands it to its drive here.
class LastCommand final : public hal::Actuator {
 public:
  hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override {
    last = cmd;
    ++count;
    return hal::ActuatorStatus::ok;
  }
  hal::ActuatorCommand last{};
  std::uint32_t count{0};
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"one formation vehicle node on a SocketCAN interface"};
  std::string iface;
  std::uint32_t periods = 0;
  cli.add_option("interface", iface, "CAN interface, e.g. vcan0 or can0")->required();
  cli.add_option("--periods", periods, "control periods to run (0 = until killed)");
  CLI11_PARSE(cli, argc, argv);

  hal::SocketCanPort can;
  if (const hal::CanStatus s = can.open(iface.c_str()); s != hal::CanStatus::ok) {
    std::fprintf(stderr, "formation-example-host: cannot open %s: %s\n", iface.c_str(), hal::to_string(s));
    return 1;
  }
  ParkedSensor sensor;
  LastCommand actuator;
  fnode::VehicleNode node{app::kNodeConfig, can, sensor, actuator};
  if (node.config_error() != fnode::NodeConfigError::ok) {
    std::fprintf(stderr, "formation-example-host: invalid node configuration\n");
    return 1;
  }
  static_cast<void>(node.announce());
  hal::LinuxPeriodicTick tick;
  if (!tick.start(1'000'000u / app::kNodeConfig.controller.rate_hz)) {
    std::fprintf(stderr, "formation-example-host: cannot start the period timer\n");
    return 1;
  }
  for (std::uint32_t n = 0; periods == 0 || n < periods; ++n) {
    hal::Tick t{};
    if (const hal::TickStatus s = tick.wait(t); s != hal::TickStatus::new_period) {
      std::fprintf(stderr, "formation-example-host: tick %s\n", hal::to_string(s));
      return 1;
    }
    sensor.set_tick(t.number);
    static_cast<void>(node.step(t));
  }
  const fnode::NodeCounters& c = node.counters();
  std::printf("formation-example-host: steps %u tx_frames %u tx_failures %u rx_frames %u ticks_missed %u commands %u\n",
              c.steps, c.tx_frames, c.tx_failures, c.rx_frames, c.ticks_missed, actuator.count);
  return c.steps == periods && actuator.count == periods ? 0 : 1;
}
