// Writes the seed corpora of the node and codec fuzz targets from real traffic: the
// frames of a three-vehicle chain (vehicles 1 -> 2 -> 3 of each scenario the node
// target uses) flown by VehicleNodes on the fake bus with unicycle plants, as vehicle 3
// receives them, period by period, in the node target's operation format
// (fuzz_node.cpp), and every frame kind as fuzz_codec reads it.
// Usage: make_seeds CORPUS_DIR   (writes CORPUS_DIR/node/* and CORPUS_DIR/codec/*)
// Run by tests/fuzz/make_corpus.sh; the output is committed.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fixed/host_convert.hpp"
#include "hal/fake/fake_bus.hpp"
#include "node/vehicle_node.hpp"
#include "protocol/protocol.hpp"
#include "scenario/scenario.hpp"
#include "vehicle/node_config_builder.hpp"
#include "world/unicycle.hpp"

namespace {

class Sensor final : public hal::PositionSensor {
 public:
  const sim::UnicycleState* plant{nullptr};
  bool velocity{true};
  std::uint32_t tick{0};
  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    out.x = fx::host::to_pos(plant->x);
    out.y = fx::host::to_pos(plant->y);
    out.vx = fx::host::to_q<16>(plant->v * std::cos(plant->psi));
    out.vy = fx::host::to_q<16>(plant->v * std::sin(plant->psi));
    out.velocity_valid = velocity;
    out.tick = tick;
    return hal::SensorStatus::ok;
  }
};

class Act final : public hal::Actuator {
 public:
  hal::ActuatorCommand last{};
  hal::ActuatorStatus command(const hal::ActuatorCommand& c) noexcept override {
    last = c;
    return hal::ActuatorStatus::ok;
  }
};

void put_frame(std::vector<std::uint8_t>& out, const hal::CanFrame& f) {
  const std::uint16_t id = static_cast<std::uint16_t>((f.id & 0x7FFu) | (f.remote ? 0x8000u : 0u));
  out.push_back(static_cast<std::uint8_t>(id));
  out.push_back(static_cast<std::uint8_t>(id >> 8));
  out.push_back(f.len);
  for (std::uint8_t x : f.data) out.push_back(x);
}

void write(const std::filesystem::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream o(p, std::ios::binary);
  o.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

constexpr std::uint8_t kOpFrame = 0;  // fuzz_node.cpp: op % 9 == 0
constexpr std::uint8_t kOpStep = 17;  // op % 9 == 8, no missed ticks, sensor refreshed

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds CORPUS_DIR\n");
    return 2;
  }
  const std::filesystem::path root(argv[1]);
  std::filesystem::create_directories(root / "node");
  std::filesystem::create_directories(root / "codec");
  const char* names[] = {"default.toml", "paper-case4-luenberger.toml", "paper-case4-passive-k5.toml",
                         "paper-rate-free.toml"};
  std::vector<hal::CanFrame> every;  // one of each kind seen, for the codec corpus
  for (std::uint8_t k = 0; k < 4; ++k) {
    const scenario::Scenario s = scenario::load_file(std::string(FORMATION_SCENARIO_DIR) + "/" + names[k]);
    std::vector<fnode::NodeConfig> cfg;
    for (int id = 1; id <= 3; ++id) cfg.push_back(vehicle::make_node_config(s, id));
    hal::fake::FakeBus<4, 256, 512> bus{7};  // ports 0..2: vehicles, 3: what vehicle 3 sees
    std::vector<sim::UnicycleState> plant;
    std::vector<std::unique_ptr<Sensor>> sensor;
    std::vector<std::unique_ptr<Act>> act;
    std::vector<std::unique_ptr<fnode::VehicleNode>> node;
    for (int i = 0; i < 3; ++i) {
      const auto& v = s.vehicles[static_cast<std::size_t>(i)];
      plant.push_back({v.initial.x, v.initial.y, v.initial.psi, v.initial.v});
    }
    for (int i = 0; i < 3; ++i) {
      sensor.push_back(std::make_unique<Sensor>());
      sensor.back()->plant = &plant[static_cast<std::size_t>(i)];
      sensor.back()->velocity = cfg[0].controller.rate_source == fc::RateSource::Measured;
      act.push_back(std::make_unique<Act>());
      node.push_back(std::make_unique<fnode::VehicleNode>(cfg[static_cast<std::size_t>(i)], bus.port(static_cast<std::size_t>(i)),
                                                          *sensor.back(), *act.back()));
    }
    std::vector<std::uint8_t> seed{k, 7, 0, 0, 0, 0};  // config, bus seed, first tick (u32)
    const double dt = 1.0 / s.sim.control_rate_hz;
    for (std::uint32_t t = 0; t < 150; ++t) {
      for (int i = 0; i < 3; ++i) {
        sensor[static_cast<std::size_t>(i)]->tick = t;
        node[static_cast<std::size_t>(i)]->step(hal::Tick{t, 0, 0});
      }
      bus.step();
      hal::CanFrame f;
      while (bus.port(3).receive(f) == hal::CanStatus::ok) {
        if (proto::parse_id(f.id).node == 3) continue;  // vehicle 3's own frames: it does not receive them
        seed.push_back(kOpFrame);
        put_frame(seed, f);
        bool have = false;
        for (const hal::CanFrame& e : every) have = have || proto::parse_id(e.id).kind == proto::parse_id(f.id).kind;
        if (!have) every.push_back(f);
      }
      seed.push_back(kOpStep);
      for (int i = 0; i < 3; ++i) {
        const hal::ActuatorCommand& c = act[static_cast<std::size_t>(i)]->last;
        plant[static_cast<std::size_t>(i)] = sim::unicycle_step(
            plant[static_cast<std::size_t>(i)], {fx::host::to_double(c.v_dot), fx::host::to_double(c.omega)}, dt);
      }
      // a seed per scenario of 150 periods, and a short one (the first 20)
      if (t == 19) write(root / "node" / ("chain-" + std::to_string(k) + "-20"), seed);
    }
    write(root / "node" / ("chain-" + std::to_string(k) + "-150"), seed);
  }
  // Frames of the kinds the nodes do not send (world, SYNC master), from the encoders.
  {
    proto::Sync sy;
    sy.tick = 1234;
    every.push_back(proto::encode(sy).frame);
    proto::SensorPos sp;
    sp.vehicle = 3;
    sp.x = proto::wrap_position(fx::host::to_pos(-0.2));
    sp.y = proto::wrap_position(fx::host::to_pos(0.2));
    every.push_back(proto::encode(sp).frame);
    proto::SensorVel sv;
    sv.vehicle = 3;
    sv.vx = fx::host::to_q<16>(0.5);
    every.push_back(proto::encode(sv).frame);
    proto::StateAbsPos ap;
    ap.vehicle = 2;
    ap.x = 77;
    every.push_back(proto::encode(ap).frame);
    proto::StateAbsVel av;
    av.vehicle = 2;
    av.valid = false;
    every.push_back(proto::encode(av).frame);
    proto::Actuator ac;
    ac.vehicle = 3;
    ac.vdot = fx::host::to_q<16>(-1.2);
    ac.omega = fx::Rate::from_raw(-26353589);  // -pi/2 at 2^-24
    every.push_back(proto::encode(ac).frame);
  }
  int n = 0;
  for (const hal::CanFrame& f : every) {
    std::vector<std::uint8_t> seed{14, 13};  // the nondimensional STATE_DEV scale
    put_frame(seed, f);
    write(root / "codec" / ("kind-" + std::to_string(static_cast<int>(proto::parse_id(f.id).kind))), seed);
    ++n;
  }
  std::printf("make_seeds: node seeds for 4 scenarios, %d codec seeds in %s\n", n, root.c_str());
  return 0;
}
