// Test harness for the vehicle node: N nodes on a fake CAN bus, each with a unicycle
// plant (host_sim/world/unicycle.hpp) behind a fake sensor and actuator, plus one
// monitor port that sees every frame the nodes send.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "fixed/host_convert.hpp"
#include "hal/fake/fake_bus.hpp"
#include "node/vehicle_node.hpp"
#include "protocol/protocol.hpp"
#include "scenario/scenario.hpp"
#include "vehicle/node_config_builder.hpp"
#include "world/metrics.hpp"
#include "world/unicycle.hpp"

namespace nodetest {

/// Seed of the fault-injection tests: FORMATION_SEED from the environment or a default;
/// printed once so a failure can be replayed.
inline std::uint64_t seed() {
  static const std::uint64_t s = [] {
    const char* e = std::getenv("FORMATION_SEED");
    const std::uint64_t v = e != nullptr ? std::strtoull(e, nullptr, 0) : 0x6E0DE2026u;
    std::printf("\n[node tests] FORMATION_SEED=%llu\n", static_cast<unsigned long long>(v));
    return v;
  }();
  return s;
}

/// The three-vehicle chain V1 (reference) -> V2 -> V3 of the paper's platoon 1, case 4
/// gains and initial conditions of host_sim/scenarios/default.toml.
inline const char* const kChainToml = R"(
name = "node-chain"
plant = "unicycle"
[sim]
duration = 6.0
mode = "lockstep"
control_rate_hz = 100
world_substeps = 4
[reference]
type = "constant_acceleration"
p0 = [0.0, 0.0]
v0 = [0.5, 0.0]
a = [1.0, 0.0]
[law]
type = "leader_follower"
case = 4
[estimator]
type = "measured"
[limits]
a_max = 1.2
omega_max_deg = 90.0
v_min = 0.05
[metrics]
tolerance = 0.10
[[vehicles]]
id = 1
lead = "reference"
slot = [0.0, 0.0]
initial = { x = 0.02, y = -0.02, psi_deg = 8.0, v = 0.47 }
gains = { kp = 1.5, kv = 1.75, cp = 1.5, cv = 1.75 }
[[vehicles]]
id = 2
lead = 1
slot = [-0.1, 0.1]
initial = { x = -0.06, y = 0.075, psi_deg = -6.0, v = 0.53 }
gains = { kp = 1.25, kv = 1.5, cp = 1.25, cv = 1.5 }
[[vehicles]]
id = 3
lead = 2
slot = [-0.2, 0.2]
initial = { x = -0.17, y = 0.21, psi_deg = 0.0, v = 0.5 }
gains = { kp = 1.0, kv = 1.4, cp = 1.0, cv = 1.4 }
)";

inline scenario::Scenario chain_scenario() { return scenario::load_string(kChainToml, "node-chain.toml"); }

/// Sensor fed from a plant state; `available` false makes it report no new sample.
class PlantSensor final : public hal::PositionSensor {
 public:
  const sim::UnicycleState* plant{nullptr};
  std::uint32_t tick{0};
  bool available{true};
  int reads{0};

  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    ++reads;
    if (plant == nullptr) return hal::SensorStatus::no_data;
    if (!available) {
      if (!have_) return hal::SensorStatus::no_data;
      out = last_;
      return hal::SensorStatus::stale;
    }
    last_.x = fx::host::to_pos(plant->x);
    last_.y = fx::host::to_pos(plant->y);
    last_.vx = fx::host::to_q<16>(plant->v * std::cos(plant->psi));
    last_.vy = fx::host::to_q<16>(plant->v * std::sin(plant->psi));
    last_.velocity_valid = true;
    last_.tick = tick;
    have_ = true;
    out = last_;
    return hal::SensorStatus::ok;
  }

 private:
  hal::PositionSample last_{};
  bool have_{false};
};

class RecordingActuator final : public hal::Actuator {
 public:
  hal::ActuatorCommand last{};
  int calls{0};
  hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override {
    last = cmd;
    ++calls;
    return hal::ActuatorStatus::ok;
  }
};

/// N vehicles of a scenario (file order) on one fake bus; port N is the monitor.
template <std::size_t N>
class Formation {
 public:
  using Bus = hal::fake::FakeBus<N + 1, 256, 512>;

  explicit Formation(const scenario::Scenario& s, const vehicle::NodeTiming& timing = {}, std::uint64_t bus_seed = 1)
      : s_(s), bus_(bus_seed) {
    for (std::size_t i = 0; i < N; ++i) {
      const auto& v = s.vehicles.at(i);
      cfg_[i] = vehicle::make_node_config(s, v.id, timing);
      plant_[i] = sim::UnicycleState{v.initial.x, v.initial.y, v.initial.psi, v.initial.v};
      sensor_[i].plant = &plant_[i];
      node_[i].emplace(cfg_[i], bus_.port(i), sensor_[i], act_[i]);
    }
    metrics_.emplace(s.lead_indices(), s.desired_separations(), s.metrics.tolerance);
  }

  /// One control period: sample, every node steps, the plants integrate the commands
  /// (unless frozen), the bus delivers what was sent.
  void step() {
    const double dt = s_.sim.period();
    std::vector<sim::Vec2> pos;
    for (std::size_t i = 0; i < N; ++i) pos.push_back({plant_[i].x, plant_[i].y});
    metrics_->observe(time(), pos);
    for (std::size_t i = 0; i < N; ++i) {
      sensor_[i].tick = tick_;
      node_[i]->step(hal::Tick{tick_, 0, 0});
    }
    for (std::size_t i = 0; i < N; ++i) {
      sim::UnicycleInput u{fx::host::to_double(act_[i].last.v_dot), fx::host::to_double(act_[i].last.omega)};
      if (coast_[i]) u = sim::UnicycleInput{0.0, 0.0};
      plant_[i] = sim::unicycle_step(plant_[i], u, dt, s_.sim.world_substeps);
    }
    bus_.step();
    monitor_drain();
    ++tick_;
  }

  void run_until(double t) {
    while (time() < t - 1e-9) step();
  }

  [[nodiscard]] double time() const { return static_cast<double>(tick_) * s_.sim.period(); }
  [[nodiscard]] std::uint32_t tick() const { return tick_; }

  /// Position error of vehicle i from its slot (p_r + slot) at the current tick.
  [[nodiscard]] double slot_error(std::size_t i) const {
    const auto r = s_.reference.position(time());
    const auto& v = s_.vehicles[i];
    return std::hypot(plant_[i].x - (r.x + v.slot.x), plant_[i].y - (r.y + v.slot.y));
  }
  /// Spacing error of vehicle i from vehicle j: |(p_i - p_j) - (slot_i - slot_j)|.
  [[nodiscard]] double spacing_error(std::size_t i, std::size_t j) const {
    const auto& vi = s_.vehicles[i];
    const auto& vj = s_.vehicles[j];
    return std::hypot(plant_[i].x - plant_[j].x - (vi.slot.x - vj.slot.x),
                      plant_[i].y - plant_[j].y - (vi.slot.y - vj.slot.y));
  }

  fnode::VehicleNode& node(std::size_t i) { return *node_[i]; }
  Bus& bus() { return bus_; }
  sim::UnicycleState& plant(std::size_t i) { return plant_[i]; }
  PlantSensor& sensor(std::size_t i) { return sensor_[i]; }
  RecordingActuator& actuator(std::size_t i) { return act_[i]; }
  const fnode::NodeConfig& config(std::size_t i) const { return cfg_[i]; }
  sim::FormationMetrics& metrics() { return *metrics_; }
  /// The plant of vehicle i ignores its commands (drive failure: v_dot = omega = 0).
  void set_coast(std::size_t i, bool on) { coast_[i] = on; }

  /// Latest STATUS frame the monitor saw from vehicle `id`.
  [[nodiscard]] std::optional<proto::Status> status_of(std::uint8_t id) const {
    if (id == 0 || id > 63 || !status_[id]) return std::nullopt;
    return status_[id];
  }
  /// Every STATUS mode vehicle `id` reported, in order.
  [[nodiscard]] const std::vector<proto::Status>& status_log(std::uint8_t id) const { return status_log_[id]; }

 private:
  void monitor_drain() {
    hal::CanFrame f;
    auto& mon = bus_.port(N);
    while (true) {
      const hal::CanStatus st = mon.receive(f);
      if (st == hal::CanStatus::empty) break;
      if (st != hal::CanStatus::ok) continue;
      proto::Status m;
      if (proto::decode(f, m) == proto::DecodeStatus::ok) {
        status_[m.vehicle] = m;
        status_log_[m.vehicle].push_back(m);
      }
    }
  }

  const scenario::Scenario& s_;
  Bus bus_;
  std::array<fnode::NodeConfig, N> cfg_{};
  std::array<sim::UnicycleState, N> plant_{};
  std::array<PlantSensor, N> sensor_{};
  std::array<RecordingActuator, N> act_{};
  std::array<std::optional<fnode::VehicleNode>, N> node_{};
  std::array<bool, N> coast_{};
  std::optional<sim::FormationMetrics> metrics_;
  std::array<std::optional<proto::Status>, 64> status_{};
  std::array<std::vector<proto::Status>, 64> status_log_{};
  std::uint32_t tick_{0};
};

}  // namespace nodetest
