// hal::LinuxClock and hal::LinuxPeriodicTick: behaviour only (numbering, missed-period
// accounting, stop), no timing assertions.
#include <CppUTest/TestHarness.h>

#include <time.h>

#include "hal/linux/linux_clock.hpp"
#include "hal/linux/socketcan_port.hpp"

using hal::Tick;
using hal::TickStatus;

TEST_GROUP(LinuxClock){};

TEST(LinuxClock, NeverDecreases) {
  hal::LinuxClock c;
  const hal::Clock& iface = c;
  std::uint64_t prev = iface.now_us();
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t t = iface.now_us();
    CHECK(t >= prev);
    prev = t;
  }
}

TEST_GROUP(LinuxPeriodicTick){};

TEST(LinuxPeriodicTick, NotStartedIsStopped) {
  hal::LinuxPeriodicTick t;
  Tick k;
  CHECK(t.poll(k) == TickStatus::stopped);
  CHECK(t.wait(k) == TickStatus::stopped);
  CHECK(!t.start(0));
}

TEST(LinuxPeriodicTick, PeriodZeroAtOnceThenConsecutiveNumbers) {
  hal::LinuxPeriodicTick t;
  CHECK(t.start(2000));
  LONGS_EQUAL(2000, t.period_us());
  CHECK(t.fd() >= 0);
  Tick k;
  CHECK(t.wait(k) == TickStatus::new_period);
  LONGS_EQUAL(0, k.number);
  std::uint32_t expect = 1;
  std::uint64_t prev_start = k.start_us;
  for (int i = 0; i < 5; ++i) {
    CHECK(t.wait(k) == TickStatus::new_period);
    // Numbering is gap-free once the missed periods are counted.
    LONGS_EQUAL(expect + k.missed, k.number);
    CHECK(k.start_us == prev_start + 2000u * (1u + k.missed));
    prev_start = k.start_us;
    expect = k.number + 1;
  }
  t.stop();
  CHECK(t.poll(k) == TickStatus::stopped);
}

TEST(LinuxPeriodicTick, OverrunReportsMissedPeriods) {
  hal::LinuxPeriodicTick t;
  CHECK(t.start(1000));
  Tick k;
  CHECK(t.wait(k) == TickStatus::new_period);
  timespec ts{0, 20'000'000};  // "overrun" 20 periods: the next report must say so
  nanosleep(&ts, nullptr);
  CHECK(t.poll(k) == TickStatus::new_period);
  CHECK(k.missed >= 19);
  LONGS_EQUAL(k.missed + 1, k.number);
  CHECK(t.poll(k) == TickStatus::not_yet || k.missed == 0);
}

TEST_GROUP(SocketCanNoKernel){};

// Runs on any host, with or without CAN in the kernel.
TEST(SocketCanNoKernel, MissingInterfaceIsNoDevice) {
  hal::SocketCanPort p;
  CHECK(p.open("nosuchcan3") == hal::CanStatus::no_device);
  STRCMP_EQUAL("nosuchcan3", p.interface_name());  // kept for diagnostics
  CHECK(p.open("0123456789abcdef") == hal::CanStatus::invalid_argument);
  hal::CanFrame f;
  CHECK(p.receive(f) == hal::CanStatus::not_ready);
  CHECK(p.set_filters({}) == hal::CanStatus::not_ready);
}
