// libFuzzer target: one fnode::VehicleNode on the fake bus (hal/fake), fed an arbitrary
// sequence of operations decoded from the input: frames put on the bus (arbitrary ones,
// and well-formed STATE_DEV / REF_CHECK frames of its lead and lead's lead with
// arbitrary fields), control periods (with missed ticks), sensor failures and jumps,
// actuator statuses, bus states. The configuration is vehicle 3 (lead 2, lead's lead 1)
// of one of four shipped scenarios (measured rate, Luenberger, passive filter,
// rate-free), chosen by the first byte.
// Invariants checked after every period (besides no crash and no UB):
//  - the command is inside its limits: |v_dot| <= a_max, |omega| <= omega_max; zero when
//    the law did not run;
//  - every counter (NodeCounters, the per-reason rejection totals) only grows;
//  - every frame taken from the port is counted once: rx_frames = used + ignored +
//    the sum of the rejection totals;
//  - every frame the node sends decodes (with its own kind's decoder) and names the
//    node as its sender.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fixed/host_convert.hpp"
#include "fuzz_common.hpp"
#include "hal/fake/fake_bus.hpp"
#include "node/vehicle_node.hpp"
#include "protocol/secoc.hpp"
#include "protocol/protocol.hpp"
#include "scenario/scenario.hpp"
#include "vehicle/node_config_builder.hpp"
#include "world/unicycle.hpp"

namespace {

constexpr int kVehicle = 3;

std::vector<fnode::NodeConfig>& configs() {
  static std::vector<fnode::NodeConfig> c;
  return c;
}
std::vector<sim::UnicycleState>& initial_states() {
  static std::vector<sim::UnicycleState> c;
  return c;
}

class FuzzSensor final : public hal::PositionSensor {
 public:
  hal::SensorStatus status{hal::SensorStatus::ok};
  hal::PositionSample sample{};
  hal::SensorStatus read(hal::PositionSample& out) noexcept override {
    if (status == hal::SensorStatus::ok || status == hal::SensorStatus::stale) out = sample;
    return status;
  }
};

class FuzzActuator final : public hal::Actuator {
 public:
  hal::ActuatorStatus status{hal::ActuatorStatus::ok};
  hal::ActuatorCommand last{};
  int calls{0};
  hal::ActuatorStatus command(const hal::ActuatorCommand& c) noexcept override {
    last = c;
    ++calls;
    return status;
  }
};

using Bus = hal::fake::FakeBus<2, 64, 256>;

struct Snapshot {
  fnode::NodeCounters n{};
  std::array<std::uint32_t, proto::reject_count> r{};
};

Snapshot snap(const fnode::VehicleNode& node) {
  Snapshot s;
  s.n = node.counters();
  for (std::uint8_t i = 0; i < proto::reject_count; ++i) s.r[i] = node.rejects().total(static_cast<proto::Reject>(i));
  return s;
}

void check_grows(const Snapshot& a, const Snapshot& b) {
  const fnode::NodeCounters &x = a.n, &y = b.n;
  FUZZ_CHECK(y.steps == x.steps + 1);
  FUZZ_CHECK(y.rx_frames >= x.rx_frames && y.used >= x.used && y.ignored >= x.ignored);
  FUZZ_CHECK(y.rx_overruns >= x.rx_overruns && y.rx_errors >= x.rx_errors);
  FUZZ_CHECK(y.tx_frames >= x.tx_frames && y.tx_failures >= x.tx_failures);
  FUZZ_CHECK(y.sensor_misses >= x.sensor_misses && y.actuator_failures >= x.actuator_failures);
  FUZZ_CHECK(y.ticks_missed >= x.ticks_missed && y.mode_changes >= x.mode_changes);
  for (std::size_t i = 0; i < proto::reject_count; ++i) FUZZ_CHECK(b.r[i] >= a.r[i]);
}

void check_sent(const hal::CanFrame& f, const fnode::NodeConfig& cfg) {
  if (cfg.auth.enabled && secoc::is_auth_id(f)) {  // the AUTH frame after STATE_DEV (docs/security.md)
    secoc::AuthFields a;
    FUZZ_CHECK(secoc::auth_node(f) == cfg.id && secoc::unpack_auth(f, a));
    return;
  }
  const proto::ParsedId p = proto::parse_id(f.id, f.extended);
  FUZZ_CHECK(p.ok());
  FUZZ_CHECK(p.node == cfg.id);
  switch (p.kind) {
    case proto::Kind::state_dev: FUZZ_CHECK(proto::decode_state_dev(f, cfg.scale).status == proto::DecodeStatus::ok); break;
    case proto::Kind::status: {
      proto::Status m;
      FUZZ_CHECK(proto::decode(f, m) == proto::DecodeStatus::ok);
      break;
    }
    case proto::Kind::ref_check: {
      proto::RefCheck m;
      FUZZ_CHECK(proto::decode(f, m) == proto::DecodeStatus::ok);
      FUZZ_CHECK(m.check == cfg.ref_check);
      break;
    }
    default: FUZZ_CHECK(!"the node sends STATE_DEV, STATUS and REF_CHECK only");
  }
}

}  // namespace

bool verbose = false;  // FUZZ_NODE_VERBOSE=1: one line per input (what the node did)

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  verbose = std::getenv("FUZZ_NODE_VERBOSE") != nullptr;
  for (const char* name : {"default.toml", "paper-case4-luenberger.toml", "paper-case4-passive-k5.toml",
                           "paper-rate-free.toml"}) {
    const scenario::Scenario s = scenario::load_file(std::string(FORMATION_SCENARIO_DIR) + "/" + name);
    configs().push_back(vehicle::make_node_config(s, kVehicle));
    const scenario::Vehicle& v = s.vehicles[*s.index_of(kVehicle)];
    initial_states().push_back({v.initial.x, v.initial.y, v.initial.psi, v.initial.v});
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes b(data, size);
  const std::size_t which = b.u8() % configs().size();
  const fnode::NodeConfig& cfg = configs()[which];
  const sim::UnicycleState start = initial_states()[which];
  Bus bus{b.u8()};
  FuzzSensor sensor;
  FuzzActuator act;
  sim::UnicycleState plant = start;
  fnode::VehicleNode node(cfg, bus.port(0), sensor, act);
  FUZZ_CHECK(node.config_error() == fnode::NodeConfigError::ok);
  const std::int32_t a_max = cfg.controller.transform.a_max.raw, w_max = cfg.controller.transform.omega_max.raw;
  const bool want_velocity = cfg.controller.rate_source == fc::RateSource::Measured;
  std::uint32_t tick = b.u32() & 0xFFFFu;
  bool first = true;
  Snapshot before = snap(node);
  auto sample_from_plant = [&] {
    sensor.sample.x = fx::host::to_pos(plant.x);
    sensor.sample.y = fx::host::to_pos(plant.y);
    sensor.sample.vx = fx::host::to_q<16>(plant.v * std::cos(plant.psi));
    sensor.sample.vy = fx::host::to_q<16>(plant.v * std::sin(plant.psi));
    sensor.sample.velocity_valid = want_velocity;
  };
  sample_from_plant();
  int steps = 0;
  while (!b.empty() && steps < 4000) {
    const std::uint8_t op = b.u8();
    switch (op % 9) {
      case 0:
      case 1: (void)bus.inject(fuzz::frame(b)); break;
      case 2: {  // a well-formed deviation frame of the lead or the lead's lead, any content
        proto::StateDev m;
        m.vehicle = (op & 0x10) != 0 ? cfg.lead_lead : cfg.lead;
        if (m.vehicle == fnode::no_vehicle) m.vehicle = 2;
        m.seq = (op & 0x20) != 0 ? static_cast<std::uint8_t>(tick & 15u) : static_cast<std::uint8_t>(b.u8() & 15u);
        m.dx = fx::Dist::from_raw(static_cast<std::int32_t>(b.u32()) >> (b.u8() & 31));
        m.dy = fx::Dist::from_raw(static_cast<std::int32_t>(b.u32()) >> (b.u8() & 31));
        m.dvx = fx::Vel::from_raw(static_cast<std::int32_t>(b.u32()) >> (b.u8() & 31));
        m.dvy = fx::Vel::from_raw(static_cast<std::int32_t>(b.u32()) >> (b.u8() & 31));
        m.has_velocity = (op & 0x40) == 0;
        (void)bus.inject(proto::encode(m, cfg.scale).frame);
        break;
      }
      case 3: {  // a REF_CHECK from anyone, right or wrong
        proto::RefCheck rc;
        rc.node = static_cast<std::uint8_t>(b.u8() & 63u);
        rc.seq = static_cast<std::uint8_t>(b.u8() & 15u);
        rc.check = (op & 0x10) != 0 ? cfg.ref_check : b.u32();
        rc.version = (op & 0x20) != 0 ? proto::protocol_version : b.u8();
        (void)bus.inject(proto::encode(rc).frame);
        break;
      }
      case 4: sensor.status = static_cast<hal::SensorStatus>(b.u8() % 4); break;
      case 5: {  // a jump of the measured state: anywhere in the formats' range
        sensor.sample.x = fx::Pos::from_raw(static_cast<std::int64_t>(b.u64()) >> (b.u8() & 63));
        sensor.sample.y = fx::Pos::from_raw(static_cast<std::int64_t>(b.u64()) >> (b.u8() & 63));
        sensor.sample.vx = fx::Vel::from_raw(static_cast<std::int32_t>(b.u32()));
        sensor.sample.vy = fx::Vel::from_raw(static_cast<std::int32_t>(b.u32()));
        sensor.sample.velocity_valid = (op & 0x10) != 0;
        break;
      }
      case 6: act.status = static_cast<hal::ActuatorStatus>(b.u8() % 6); break;
      case 7: {
        const std::uint8_t k = b.u8();
        if ((k & 4u) != 0) {
          bus.set_tx_blocked(0, (k & 1u) != 0);
        } else {
          bus.force_state(0, static_cast<hal::CanState>(k % 3));
        }
        break;
      }
      default: {  // one control period
        std::uint32_t missed = 0;
        if ((op & 0x70) == 0x70) missed = b.u8();
        if ((op & 0xF0) == 0xF0) missed = b.u16();
        tick = first ? tick : tick + 1u + missed;
        const hal::Tick t{tick, 0, first ? 0u : missed};
        first = false;
        bus.step();  // delivers what was injected since the last period (to the monitor too)
        {
          hal::CanFrame g;
          while (bus.port(1).receive(g) != hal::CanStatus::empty) {
          }
        }
        sensor.sample.tick = tick;
        const fnode::StepReport& r = node.step(t);
        ++steps;
        // the command inside its limits (zero when the law did not run)
        FUZZ_CHECK(r.command.v_dot.raw >= -a_max && r.command.v_dot.raw <= a_max);
        FUZZ_CHECK(r.command.omega.raw >= -w_max && r.command.omega.raw <= w_max);
        if (!r.law_ran) FUZZ_CHECK(r.command.v_dot.raw == 0 && r.command.omega.raw == 0);
        FUZZ_CHECK(act.last == r.command);
        const Snapshot now = snap(node);
        check_grows(before, now);
        std::uint64_t rejected = 0;
        for (std::uint32_t x : now.r) rejected += x;
        // every frame counted once: used, ignored, rejected, or (authentication on) still
        // held for its AUTH frame (docs/security.md)
        FUZZ_CHECK(static_cast<std::uint64_t>(now.n.rx_frames) ==
                   now.n.used + now.n.ignored + rejected + node.auth_held());
        before = now;
        // what the node sent is well formed (the monitor port now sees only the node's)
        bus.step();
        hal::CanFrame f;
        hal::CanStatus s;
        while ((s = bus.port(1).receive(f)) != hal::CanStatus::empty) {
          if (s == hal::CanStatus::ok) check_sent(f, cfg);
        }
        // the plant follows the command (keeps the sensor realistic between jumps)
        plant = sim::unicycle_step(plant, {fx::host::to_double(r.command.v_dot), fx::host::to_double(r.command.omega)}, 0.01);
        if (std::abs(plant.x) < 1e6 && std::abs(plant.y) < 1e6 && std::abs(plant.v) < 1e3) {
          if ((op & 0x08) == 0) sample_from_plant();
        } else {
          plant = start;
        }
        break;
      }
    }
  }
  if (verbose) {
    const fnode::NodeCounters& c = node.counters();
    std::printf("config %zu: %u steps, %u frames (%u used, %u ignored), mode %u, %u sent\n", which, c.steps, c.rx_frames,
                c.used, c.ignored, static_cast<unsigned>(node.mode()), c.tx_frames);
  }
  return 0;
}
