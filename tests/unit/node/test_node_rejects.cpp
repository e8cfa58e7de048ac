// Bad input never corrupts state: two identical nodes (twins) get the same good lead
// frames; one of them also gets bad frames. Every bad frame must be counted against
// exactly one rejection reason, and the twins must stay bit-identical (commands, the
// lead state they use, the state frames they send).
#include <CppUTest/TestHarness.h>

#include <array>
#include <memory>
#include <vector>

#include "node_harness.hpp"

namespace {

using Bus2 = hal::fake::FakeBus<2, 256, 512>;

/// Forwards to a port and records what the node sends (the monitor port also sees the
/// frames the test injects, so it cannot tell them apart).
class RecordingPort final : public hal::CanPort {
 public:
  explicit RecordingPort(hal::CanPort& p) : inner_(p) {}
  std::vector<hal::CanFrame> sent;
  hal::CanStatus send(const hal::CanFrame& f) noexcept override {
    sent.push_back(f);
    return inner_.send(f);
  }
  hal::CanStatus receive(hal::CanFrame& out) noexcept override { return inner_.receive(out); }
  hal::CanStatus set_filters(std::span<const hal::CanFilter> flt) noexcept override { return inner_.set_filters(flt); }
  std::size_t filter_capacity() const noexcept override { return inner_.filter_capacity(); }
  hal::CanState state() const noexcept override { return inner_.state(); }
  hal::CanCounters counters() const noexcept override { return inner_.counters(); }

 private:
  hal::CanPort& inner_;
};

/// One node on its own bus (port 0), a monitor (port 1), a plant.
struct Rig {
  explicit Rig(const fnode::NodeConfig& c, const sim::UnicycleState& p0) : cfg(c), plant(p0) {
    sensor.plant = &plant;
    node.emplace(cfg, port, sensor, act);
  }
  fnode::NodeConfig cfg;
  Bus2 bus{1};
  RecordingPort port{bus.port(0)};
  sim::UnicycleState plant;
  nodetest::PlantSensor sensor;
  nodetest::RecordingActuator act;
  std::optional<fnode::VehicleNode> node;
  std::vector<hal::CanFrame> sent_state;  // STATE_DEV frames the node sent
  std::optional<proto::Status> status;

  void step(std::uint32_t k) {
    sensor.tick = k;
    node->step(hal::Tick{k, 0, 0});
    plant = sim::unicycle_step(plant, {fx::host::to_double(act.last.v_dot), fx::host::to_double(act.last.omega)}, 0.01);
  }
  void deliver() {
    bus.step();
    hal::CanFrame f;
    while (bus.port(1).receive(f) == hal::CanStatus::ok) {
      proto::Status m;
      if (proto::decode(f, m) == proto::DecodeStatus::ok && m.vehicle == 2) status = m;
    }
    for (const hal::CanFrame& out : port.sent) {
      if (proto::parse_id(out.id).kind == proto::Kind::state_dev) sent_state.push_back(out);
    }
    port.sent.clear();
  }
};

/// V1's deviation frame of tick k (a slow drift so that every frame differs).
hal::CanFrame lead_frame(std::uint32_t k, std::uint8_t from = 1) {
  proto::StateDev m;
  m.vehicle = from;
  m.seq = static_cast<std::uint8_t>(k & 15u);
  m.dx = fx::Dist::from_raw(static_cast<std::int32_t>(200 * k));
  m.dy = fx::Dist::from_raw(-static_cast<std::int32_t>(100 * k));
  m.dvx = fx::Vel::from_raw(400);
  m.dvy = fx::Vel::from_raw(-200);
  return proto::encode(m, proto::DevScale::nondimensional()).frame;
}

hal::CanFrame with_dev_bits(hal::CanFrame f, unsigned start, std::int64_t code) {
  std::uint64_t w = proto::bits::load_le(f.data, f.len);
  proto::bits::put_s(w, start, proto::dev_bits, code);
  proto::bits::store_le(w, f.data, f.len);
  return f;
}

using Counts = std::array<std::uint32_t, proto::reject_count>;

Counts counts(const fnode::VehicleNode& n) {
  Counts c{};
  for (std::uint8_t i = 0; i < proto::reject_count; ++i) c[i] = n.rejects().total(static_cast<proto::Reject>(i));
  return c;
}

/// The twin experiment. `bad(k)` returns the bad frames to put on the bus of twin A
/// after the good lead frame of tick k (delivered to both at the end of tick k).
template <class Bad>
void twin_run(Bad bad, const Counts& expected, std::uint32_t ticks = 40) {
  const scenario::Scenario s = nodetest::chain_scenario();
  const fnode::NodeConfig cfg = vehicle::make_node_config(s, 2);
  const auto& v = s.vehicles[1];
  const sim::UnicycleState p0{v.initial.x, v.initial.y, v.initial.psi, v.initial.v};
  auto a = std::make_unique<Rig>(cfg, p0);
  auto b = std::make_unique<Rig>(cfg, p0);
  for (std::uint32_t k = 0; k < ticks; ++k) {
    a->step(k);
    b->step(k);
    CHECK(a->act.last == b->act.last);
    CHECK(a->node->lead_deviation() == b->node->lead_deviation());
    CHECK(a->node->last().lead_dev == b->node->last().lead_dev);
    CHECK(a->node->mode() == b->node->mode());
    CHECK_EQUAL(a->node->controller().observer(0).deviation_q32(), b->node->controller().observer(0).deviation_q32());
    const hal::CanFrame good = lead_frame(k);
    CHECK(a->bus.inject(good) == hal::CanStatus::ok);
    CHECK(b->bus.inject(good) == hal::CanStatus::ok);
    for (const hal::CanFrame& f : bad(k, good)) CHECK(a->bus.inject(f) == hal::CanStatus::ok);
    a->deliver();
    b->deliver();
  }
  CHECK(a->sent_state == b->sent_state);
  CHECK(!a->sent_state.empty());
  CHECK(a->node->mode() == proto::Mode::normal);
  const Counts got = counts(*a->node);
  for (std::size_t i = 0; i < proto::reject_count; ++i) {
    UNSIGNED_LONGS_EQUAL(expected[i], got[i]);
    UNSIGNED_LONGS_EQUAL(0, counts(*b->node)[i]);
  }
  // The status frame carries the counters (7 bits each, modulo 128).
  CHECK_TRUE(a->status.has_value());
  const auto wire = a->status->rejects;  // the last STATUS sent (tick 30: after the bad frames)
  for (std::size_t i = 0; i < proto::reject_count; ++i) {
    UNSIGNED_LONGS_EQUAL(expected[i] & 0x7Fu, wire[i]);
  }
}

constexpr std::uint32_t kBadTick = 20;  // well after start-up

Counts one(proto::Reject r, std::uint32_t n = 1) {
  Counts c{};
  c[static_cast<std::size_t>(r)] = n;
  return c;
}

}  // namespace

TEST_GROUP(NodeRejects){};

TEST(NodeRejects, WrongLength) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      hal::CanFrame f = lead_frame(k + 1);  // would be the next, fresh frame
      f.len = 7;
      v.push_back(f);
      f.len = 0;
      v.push_back(f);
    }
    (void)g;
    return v;
  }, one(proto::Reject::wrong_length, 2));
}

TEST(NodeRejects, UnknownId) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      hal::CanFrame f = g;
      f.id = 0x7FF;  // reserved function code 31
      v.push_back(f);
      f = lead_frame(k + 1);
      f.extended = true;  // 29-bit identifier: never a protocol frame
      v.push_back(f);
      f = lead_frame(k + 1);
      f.remote = true;
      f.len = 8;
      v.push_back(f);
      f = g;
      f.id = 0x045;  // SYNC from node 5: only node 0 may send SYNC
      f.len = 4;
      v.push_back(f);
    }
    return v;
  }, one(proto::Reject::unknown_id, 4));
}

TEST(NodeRejects, OutOfRange) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      (void)g;
      v.push_back(with_dev_bits(lead_frame(k + 1), 0, -proto::dev_limit - 1));   // dx "not available"
      v.push_back(with_dev_bits(lead_frame(k + 2), 30, -proto::dev_limit - 1));  // only dvx n/a
    }
    return v;
  }, one(proto::Reject::out_of_range, 2));
}

TEST(NodeRejects, SequenceRepeatedOrBackwards) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      v.push_back(g);                 // the same frame again (CAN can deliver twice)
      v.push_back(lead_frame(k - 1));  // the previous one: backwards, but young enough
    }
    return v;
  }, one(proto::Reject::sequence, 2));
}

TEST(NodeRejects, SpoofOfOwnIdentity) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      (void)g;
      v.push_back(lead_frame(k, 2));  // a STATE_DEV claiming to be from vehicle 2 (us)
      proto::Status st;
      st.vehicle = 2;
      v.push_back(proto::encode(st).frame);
      hal::CanFrame bad_len = lead_frame(k, 2);
      bad_len.len = 3;  // a spoof is a spoof whatever else is wrong with it
      v.push_back(bad_len);
    }
    return v;
  }, one(proto::Reject::spoof, 3));
}

TEST(NodeRejects, StaleFrame) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      (void)g;
      // Sampled 5 ticks before the good one: age 6 when used at tick k + 1 (limit 4).
      v.push_back(lead_frame(k - 5));
    }
    return v;
  }, one(proto::Reject::stale, 1));
}

// REF_CHECK frames that do not decode are rejected and counted like any other frame:
// reserved bits 44..47 set (out_of_range), a short one (wrong_length); a good one from
// another node with the right check value is used, not counted (checked through the
// twin: it changes nothing).
TEST(NodeRejects, MalformedRefCheckIsCounted) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    (void)g;
    if (k == kBadTick) {
      const scenario::Scenario s = nodetest::chain_scenario();
      proto::RefCheck rc;
      rc.node = 1;
      rc.seq = 3;
      rc.check = vehicle::make_node_config(s, 2).ref_check;
      const hal::CanFrame ok = proto::encode(rc).frame;
      v.push_back(ok);  // good: used
      hal::CanFrame f = ok;
      std::uint64_t w = proto::bits::load_le(f.data, f.len);
      proto::bits::put(w, 44, 4, 0x5);
      proto::bits::store_le(w, f.data, f.len);
      v.push_back(f);  // reserved bits set
      f = ok;
      f.len = 5;
      v.push_back(f);  // too short
    }
    return v;
  }, [] {
    Counts c{};
    c[static_cast<std::size_t>(proto::Reject::out_of_range)] = 1;
    c[static_cast<std::size_t>(proto::Reject::wrong_length)] = 1;
    return c;
  }());
}

TEST(NodeRejects, EveryReasonOnceAndTheStatusFrameCarriesTheCounts) {
  Counts expected{};
  for (auto& c : expected) c = 1;
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    if (k == kBadTick) {
      hal::CanFrame f = lead_frame(k + 1);
      f.len = 6;
      v.push_back(f);                                                            // wrong_length
      f = g;
      f.id = 0x7C1;
      v.push_back(f);                                                            // unknown_id
      v.push_back(with_dev_bits(lead_frame(k + 1), 15, -proto::dev_limit - 1));  // out_of_range
      v.push_back(g);                                                            // sequence
      v.push_back(lead_frame(k, 2));                                             // spoof
      v.push_back(lead_frame(k - 6));                                            // stale
    }
    return v;
  }, expected);
}

TEST(NodeRejects, TrafficForOthersIsIgnoredNotRejected) {
  twin_run([](std::uint32_t k, const hal::CanFrame& g) {
    std::vector<hal::CanFrame> v;
    (void)g;
    if (k % 5 == 0) {
      v.push_back(lead_frame(k, 3));  // a vehicle we do not follow
      proto::SensorPos sp;
      sp.vehicle = 2;  // addressed to us: not a spoof (the world sends it)
      v.push_back(proto::encode(sp).frame);
      proto::Actuator ac;
      ac.vehicle = 2;  // our own actuator frame on a shared formation/io bus
      v.push_back(proto::encode(ac).frame);
      proto::Sync sy;
      sy.tick = k;
      v.push_back(proto::encode(sy).frame);
      proto::Status st;
      st.vehicle = 1;
      v.push_back(proto::encode(st).frame);
    }
    return v;
  }, Counts{});
}
