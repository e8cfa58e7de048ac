// Black-box tests of hal::fake::FakeBus through the hal::CanPort interface, one group of
// tests per behaviour and per fault. Random tests print their seed; set FORMATION_SEED
// to replay one.
#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <type_traits>

#include "hal/fake/fake_bus.hpp"

using hal::CanFilter;
using hal::CanFrame;
using hal::CanPort;
using hal::CanState;
using hal::CanStatus;
using hal::fake::FakeBus;
using hal::fake::FaultConfig;
using hal::fake::ppm_one;

namespace {

CanFrame frame(std::uint32_t id, std::uint8_t len = 2, std::uint8_t b0 = 0, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = ext;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(b0 + i);
  return f;
}

std::uint64_t test_seed() {
  static const std::uint64_t seed = [] {
    const char* s = std::getenv("FORMATION_SEED");
    const std::uint64_t v = s != nullptr ? std::strtoull(s, nullptr, 0) : 0x5EED1234ull;
    std::printf("\n[fake_bus] seed = 0x%llx (set FORMATION_SEED to replay)\n", static_cast<unsigned long long>(v));
    return v;
  }();
  return seed;
}

// Drain a port into `out`; returns the number of frames, counts overrun reports.
template <std::size_t N>
std::size_t drain(CanPort& p, std::array<CanFrame, N>& out, int* overruns = nullptr) {
  std::size_t n = 0;
  for (;;) {
    CanFrame f;
    const CanStatus s = p.receive(f);
    if (s == CanStatus::empty) break;
    if (s == CanStatus::overrun) {
      if (overruns != nullptr) ++*overruns;
      continue;
    }
    CHECK(s == CanStatus::ok);
    if (n < N) out[n] = f;
    ++n;
  }
  return n;
}

using Bus3 = FakeBus<3, 8, 32, 4>;

// The bus is large: keep test instances static-duration, not on the stack.
Bus3& fresh_bus3(std::uint64_t seed = 1) {
  static std::optional<Bus3> bus;  // static storage: the fake itself never allocates
  bus.emplace(seed);
  return *bus;
}

}  // namespace

TEST_GROUP(FakeBusBasics) {
  Bus3* bus = nullptr;
  void setup() override { bus = &fresh_bus3(); }
};

TEST(FakeBusBasics, PortIsACanPortAndFinal) {
  static_assert(std::is_base_of_v<CanPort, Bus3::Port>);
  static_assert(std::is_final_v<Bus3::Port>);
  static_assert(std::is_trivially_copyable_v<CanFrame>);
  // Owning heap memory needs a destructor that frees it: a trivially destructible bus
  // owns none (its storage is all in the object).
  static_assert(std::is_trivially_destructible_v<Bus3>);
  static_assert(std::is_trivially_destructible_v<FakeBus<64, 1024, 4096, 64>>);
  LONGS_EQUAL(4, bus->port(0).filter_capacity());
}

TEST(FakeBusBasics, FrameReachesOthersAfterStepButNotSender) {
  const CanFrame f = frame(0x123, 3, 7);
  CHECK(bus->port(0).send(f) == CanStatus::ok);
  CanFrame got;
  CHECK(bus->port(1).receive(got) == CanStatus::empty);  // not before the step
  bus->step();
  CHECK(bus->port(1).receive(got) == CanStatus::ok);
  CHECK(got == f);
  CHECK(bus->port(2).receive(got) == CanStatus::ok);
  CHECK(got == f);
  CHECK(bus->port(0).receive(got) == CanStatus::empty);  // own frame not echoed
  LONGS_EQUAL(1, bus->port(0).counters().tx_frames);
  LONGS_EQUAL(1, bus->port(1).counters().rx_frames);
  LONGS_EQUAL(0, bus->port(0).counters().rx_frames);
}

TEST(FakeBusBasics, ArbitrationOrderWithinAStep) {
  // Sent in this order; the wire order is by arbitration: 0x100 std, then 0x100<<18
  // extended (same base id, IDE recessive), then 0x101 std, then 0x300 (send order kept
  // for the two equal ones).
  CHECK(bus->port(0).send(frame(0x300, 1, 1)) == CanStatus::ok);
  CHECK(bus->port(1).send(frame(0x101, 1, 2)) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x100u << 18, 1, 3, true)) == CanStatus::ok);
  CHECK(bus->port(1).send(frame(0x100, 1, 4)) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x300, 1, 5)) == CanStatus::ok);
  bus->step();
  std::array<CanFrame, 8> got{};
  LONGS_EQUAL(5, drain(bus->port(2), got));
  const std::uint8_t expect[5] = {4, 3, 2, 1, 5};
  for (int i = 0; i < 5; ++i) LONGS_EQUAL(expect[i], got[static_cast<std::size_t>(i)].data[0]);
}

TEST(FakeBusBasics, InvalidFramesRejected) {
  CanFrame f = frame(0x800);  // 12 bits in a standard frame
  CHECK(bus->port(0).send(f) == CanStatus::invalid_frame);
  f = frame(0x1, 0);
  f.len = 9;
  CHECK(bus->port(0).send(f) == CanStatus::invalid_frame);
  f = frame(0x20000000u, 0, 0, true);
  CHECK(bus->port(0).send(f) == CanStatus::invalid_frame);
  CHECK(bus->port(0).send(frame(0x1FFFFFFFu, 8, 0, true)) == CanStatus::ok);
  LONGS_EQUAL(1, bus->in_flight());
}

TEST(FakeBusBasics, FiltersHonoured) {
  const CanFilter flt[2] = {{0x120, 0x7F0, false}, {0x5, 0x1FFFFFFF, true}};
  CHECK(bus->port(1).set_filters(flt) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x12A)) == CanStatus::ok);           // passes filter 0
  CHECK(bus->port(0).send(frame(0x13A)) == CanStatus::ok);           // no
  CHECK(bus->port(0).send(frame(0x5)) == CanStatus::ok);             // std 0x5: IDE differs
  CHECK(bus->port(0).send(frame(0x5, 2, 0, true)) == CanStatus::ok); // passes filter 1
  bus->step();
  std::array<CanFrame, 8> got{};
  LONGS_EQUAL(2, drain(bus->port(1), got));
  CHECK(got[0].extended);  // base id 0 wins arbitration over 0x12A
  LONGS_EQUAL(0x5, got[0].id);
  CHECK(!got[1].extended);
  LONGS_EQUAL(0x12A, got[1].id);
  LONGS_EQUAL(4, drain(bus->port(2), got));  // no filters: everything
  // Empty list: accept all again.
  CHECK(bus->port(1).set_filters({}) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x13A)) == CanStatus::ok);
  bus->step();
  LONGS_EQUAL(1, drain(bus->port(1), got));
}

TEST(FakeBusBasics, FilterErrorsKeepOldFilters) {
  const CanFilter one[1] = {{0x10, 0x7FF, false}};
  CHECK(bus->port(1).set_filters(one) == CanStatus::ok);
  const CanFilter five[5] = {};
  CHECK(bus->port(1).set_filters(five) == CanStatus::too_many_filters);
  const CanFilter bad[1] = {{0x800, 0x7FF, false}};
  CHECK(bus->port(1).set_filters(bad) == CanStatus::invalid_argument);
  CHECK(bus->port(0).send(frame(0x10)) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x11)) == CanStatus::ok);
  bus->step();
  std::array<CanFrame, 8> got{};
  LONGS_EQUAL(1, drain(bus->port(1), got));
  LONGS_EQUAL(0x10, got[0].id);
}

TEST(FakeBusBasics, OverrunReportedOnceAtTheLossPosition) {
  for (std::uint8_t i = 0; i < 11; ++i) CHECK(bus->port(0).send(frame(0x200, 1, i)) == CanStatus::ok);
  bus->step();  // RxDepth 8: frames 8, 9, 10 lost at port 1
  CanPort& p = bus->port(1);
  CanFrame f;
  for (std::uint8_t i = 0; i < 8; ++i) {
    CHECK(p.receive(f) == CanStatus::ok);
    LONGS_EQUAL(i, f.data[0]);
  }
  CHECK(p.receive(f) == CanStatus::overrun);
  CHECK(p.receive(f) == CanStatus::empty);
  const hal::CanCounters c = p.counters();
  LONGS_EQUAL(1, c.overruns);
  LONGS_EQUAL(3, c.rx_lost);
  LONGS_EQUAL(8, c.rx_frames);
}

TEST(FakeBusBasics, OverrunAfterPartialDrainComesAfterQueuedFrames) {
  for (std::uint8_t i = 0; i < 6; ++i) CHECK(bus->port(0).send(frame(0x200, 1, i)) == CanStatus::ok);
  bus->step();
  CanPort& p = bus->port(1);
  CanFrame f;
  CHECK(p.receive(f) == CanStatus::ok);  // 0; 5 queued, 3 free
  for (std::uint8_t i = 10; i < 15; ++i) CHECK(bus->port(0).send(frame(0x200, 1, i)) == CanStatus::ok);
  bus->step();  // 10, 11, 12 fit; 13, 14 lost
  for (int want : {1, 2, 3, 4, 5, 10, 11, 12}) {
    CHECK(p.receive(f) == CanStatus::ok);
    LONGS_EQUAL(want, f.data[0]);
  }
  CHECK(p.receive(f) == CanStatus::overrun);
  CHECK(p.receive(f) == CanStatus::empty);
  LONGS_EQUAL(2, p.counters().rx_lost);
}

TEST(FakeBusBasics, TxFullWhenTheWireTableIsFullAndWhenBlocked) {
  for (int i = 0; i < 32; ++i) CHECK(bus->port(0).send(frame(0x1)) == CanStatus::ok);
  CHECK(bus->port(0).send(frame(0x1)) == CanStatus::tx_full);
  LONGS_EQUAL(1, bus->port(0).counters().tx_would_block);
  bus->step();
  bus->set_tx_blocked(2, true);
  CHECK(bus->port(2).send(frame(0x1)) == CanStatus::tx_full);
  bus->set_tx_blocked(2, false);
  CHECK(bus->port(2).send(frame(0x1)) == CanStatus::ok);
}

TEST(FakeBusBasics, ForcedBusOffStopsSendAndReceive) {
  bus->force_state(1, CanState::bus_off);
  CHECK(bus->port(1).state() == CanState::bus_off);
  CHECK(bus->port(1).send(frame(0x1)) == CanStatus::bus_off);
  CHECK(bus->port(0).send(frame(0x2)) == CanStatus::ok);
  bus->step();
  CanFrame f;
  CHECK(bus->port(1).receive(f) == CanStatus::empty);
  CHECK(bus->port(2).receive(f) == CanStatus::ok);
  hal::CanCounters c = bus->port(1).counters();
  LONGS_EQUAL(256, c.tec);
  LONGS_EQUAL(1, c.bus_off_events);
  LONGS_EQUAL(1, c.tx_errors);
  bus->force_state(1, CanState::error_active);
  CHECK(bus->port(1).send(frame(0x1)) == CanStatus::ok);
  LONGS_EQUAL(0, bus->port(1).counters().tec);
}

TEST(FakeBusBasics, ForcedErrorPassiveIsReportedButStillWorks) {
  bus->force_state(0, CanState::error_passive);
  CHECK(bus->port(0).state() == CanState::error_passive);
  LONGS_EQUAL(128, bus->port(0).counters().tec);
  CHECK(bus->port(0).send(frame(0x7)) == CanStatus::ok);
  bus->step();
  CanFrame f;
  CHECK(bus->port(1).receive(f) == CanStatus::ok);
}

TEST(FakeBusBasics, DetachedPortNeitherSendsNorReceives) {
  bus->detach(2);
  CHECK(bus->port(2).send(frame(0x1)) == CanStatus::not_ready);
  CHECK(bus->port(0).send(frame(0x2)) == CanStatus::ok);
  bus->step();
  CanFrame f;
  CHECK(bus->port(2).receive(f) == CanStatus::empty);
  bus->attach(2);
  CHECK(bus->port(0).send(frame(0x2)) == CanStatus::ok);
  bus->step();
  CHECK(bus->port(2).receive(f) == CanStatus::ok);
}

TEST(FakeBusBasics, InjectReachesEveryPort) {
  CHECK(bus->inject(frame(0x55)) == CanStatus::ok);
  bus->step();
  CanFrame f;
  for (std::size_t i = 0; i < 3; ++i) CHECK(bus->port(i).receive(f) == CanStatus::ok);
}

// ------------------------------------------------------------------ faults

TEST_GROUP(FakeBusFaults) {
  Bus3* bus = nullptr;
  void setup() override { bus = &fresh_bus3(test_seed()); }
};

TEST(FakeBusFaults, DropAlwaysDeliversNothing) {
  FaultConfig fc;
  fc.drop_ppm = ppm_one;
  bus->set_faults(fc);
  CHECK(bus->port(0).send(frame(0x1)) == CanStatus::ok);
  bus->step();
  CanFrame f;
  CHECK(bus->port(1).receive(f) == CanStatus::empty);
  CHECK(bus->port(2).receive(f) == CanStatus::empty);
  LONGS_EQUAL(2, bus->fault_stats().dropped);  // per receiver
}

TEST(FakeBusFaults, DropRateMatchesProbability) {
  // 4000 frames x 2 receivers at p = 0.25: mean 2000 drops, sd = sqrt(8000*.25*.75) = 38.7.
  // Accept +-6 sd (false-failure odds ~2e-9).
  FaultConfig fc;
  fc.drop_ppm = 250'000;
  bus->set_faults(fc);
  std::size_t received = 0;
  for (int i = 0; i < 4000; ++i) {
    CHECK(bus->port(0).send(frame(0x1)) == CanStatus::ok);
    bus->step();
    std::array<CanFrame, 8> got{};
    received += drain(bus->port(1), got) + drain(bus->port(2), got);
  }
  const std::uint32_t dropped = bus->fault_stats().dropped;
  LONGS_EQUAL(8000, received + dropped);
  CHECK(dropped > 2000 - 233 && dropped < 2000 + 233);
}

TEST(FakeBusFaults, DelayArrivesExactlyKStepsLater) {
  FaultConfig fc;
  fc.delay_ppm = ppm_one;
  fc.delay_steps = 3;
  bus->set_faults(fc);
  CHECK(bus->port(0).send(frame(0x1, 1, 42)) == CanStatus::ok);
  CanFrame f;
  bus->step();  // would have arrived here
  for (int k = 1; k < 3; ++k) {
    CHECK(bus->port(1).receive(f) == CanStatus::empty);
    bus->step();
  }
  CHECK(bus->port(1).receive(f) == CanStatus::empty);
  bus->step();  // third extra step
  CHECK(bus->port(1).receive(f) == CanStatus::ok);
  LONGS_EQUAL(42, f.data[0]);
  CHECK(bus->port(1).receive(f) == CanStatus::empty);  // delayed once, not forever
  LONGS_EQUAL(2, bus->fault_stats().delayed);
}

TEST(FakeBusFaults, DelayReordersAcrossSteps) {
  FaultConfig fc;
  fc.delay_ppm = ppm_one;
  fc.delay_steps = 2;
  bus->set_faults(fc);
  CHECK(bus->port(0).send(frame(0x1, 1, 1)) == CanStatus::ok);
  bus->step();
  bus->set_faults(FaultConfig{});
  CHECK(bus->port(0).send(frame(0x1, 1, 2)) == CanStatus::ok);
  bus->run_until_idle();
  std::array<CanFrame, 8> got{};
  LONGS_EQUAL(2, drain(bus->port(1), got));
  LONGS_EQUAL(2, got[0].data[0]);  // the later frame overtook the delayed one
  LONGS_EQUAL(1, got[1].data[0]);
}

TEST(FakeBusFaults, DuplicateDeliversTwice) {
  FaultConfig fc;
  fc.duplicate_ppm = ppm_one;
  bus->set_faults(fc);
  const CanFrame sent = frame(0x9, 4, 3);
  CHECK(bus->port(0).send(sent) == CanStatus::ok);
  bus->step();
  std::array<CanFrame, 8> got{};
  LONGS_EQUAL(2, drain(bus->port(1), got));
  CHECK(got[0] == sent);
  CHECK(got[1] == sent);
  LONGS_EQUAL(2, bus->fault_stats().duplicated);
}

TEST(FakeBusFaults, CorruptChangesExactlyOneBitOrTheLength) {
  FaultConfig fc;
  fc.corrupt_ppm = ppm_one;
  bus->set_faults(fc);
  int len_changes = 0;
  int bit_flips = 0;
  for (int i = 0; i < 400; ++i) {
    const CanFrame sent = frame(0x321, static_cast<std::uint8_t>(i % 9), static_cast<std::uint8_t>(i));
    CHECK(bus->port(0).send(sent) == CanStatus::ok);
    bus->step();
    std::array<CanFrame, 8> got{};
    LONGS_EQUAL(1, drain(bus->port(1), got));
    drain(bus->port(2), got);
    const CanFrame& r = got[0];
    CHECK(hal::is_valid(r));
    CHECK(!(r == sent));
    if (r.len != sent.len) {
      ++len_changes;
      CHECK(r.id == sent.id);
      continue;
    }
    int diff = __builtin_popcount(r.id ^ sent.id);
    for (std::size_t b = 0; b < 8; ++b) diff += __builtin_popcount(static_cast<unsigned>(r.data[b] ^ sent.data[b]));
    LONGS_EQUAL(1, diff);
    ++bit_flips;
  }
  // Length changes are drawn with probability 1/4: 400 trials, mean 100, sd 8.7.
  CHECK(len_changes > 100 - 52 && len_changes < 100 + 52);
  LONGS_EQUAL(400, len_changes + bit_flips);
}

TEST(FakeBusFaults, ReorderShufflesAStepButLosesNothing) {
  FaultConfig fc;
  fc.reorder_ppm = ppm_one;
  bus->set_faults(fc);
  int out_of_order_steps = 0;
  for (int trial = 0; trial < 50; ++trial) {
    for (std::uint8_t i = 0; i < 6; ++i) CHECK(bus->port(0).send(frame(0x10u + i, 1, i)) == CanStatus::ok);
    bus->step();
    std::array<CanFrame, 8> got{};
    LONGS_EQUAL(6, drain(bus->port(1), got));
    unsigned seen = 0;
    bool sorted = true;
    for (std::size_t i = 0; i < 6; ++i) {
      seen |= 1u << got[i].data[0];
      if (got[i].data[0] != i) sorted = false;
    }
    LONGS_EQUAL(0x3F, seen);  // a permutation: nothing lost or duplicated
    if (!sorted) ++out_of_order_steps;
    drain(bus->port(2), got);
  }
  // A uniform shuffle of 6 is sorted with probability 1/720.
  CHECK(out_of_order_steps >= 45);
  LONGS_EQUAL(50, bus->fault_stats().reordered_steps);
}

TEST(FakeBusFaults, SameSeedSameFaultsOtherSeedOtherFaults) {
  auto run = [](std::uint64_t seed) {
    Bus3& b = fresh_bus3(seed);
    FaultConfig fc;
    fc.drop_ppm = 300'000;
    fc.duplicate_ppm = 200'000;
    fc.corrupt_ppm = 100'000;
    b.set_faults(fc);
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over what port 1 receives
    for (int i = 0; i < 200; ++i) {
      (void)b.port(0).send(frame(0x40, 8, static_cast<std::uint8_t>(i)));
      b.step();
      std::array<CanFrame, 8> got{};
      const std::size_t n = drain(b.port(1), got);
      for (std::size_t k = 0; k < n && k < 8; ++k) {
        for (std::uint8_t byte : got[k].data) h = (h ^ byte) * 1099511628211ull;
        h = (h ^ got[k].len) * 1099511628211ull;
      }
      h = (h ^ n) * 1099511628211ull;
    }
    return h;
  };
  const std::uint64_t a = run(test_seed());
  const std::uint64_t b = run(test_seed());
  const std::uint64_t c = run(test_seed() + 1);
  CHECK(a == b);
  CHECK(a != c);
}
