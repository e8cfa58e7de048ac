// The HAL conformance checks (hal/conformance) on the host: the FakeBus and the Linux
// period tick pass them, and ports and ticks with one seeded defect each fail them with
// the clause named, so the checks can fail (docs/porting.md, "Checking a port").
#include <CppUTest/TestHarness.h>

#include <cstring>
#include <memory>

#include "hal/conformance/conformance.hpp"
#include "hal/fake/fake_bus.hpp"
#include "hal/linux/linux_clock.hpp"

using hal::CanFilter;
using hal::CanFrame;
using hal::CanStatus;
using hal::conformance::Result;
using Bus = hal::fake::FakeBus<2, 16, 32, 8>;

namespace {

void step(void* ctx) noexcept { static_cast<Bus*>(ctx)->step(); }

enum class Defect { none, accepts_len9, ignores_filters, counts_invalid, drops_byte };

// A CanPort around a FakeBus port with one contract violation.
class Defective final : public hal::CanPort {
 public:
  Defective(hal::CanPort& inner, Defect d) noexcept : inner_(inner), d_(d) {}
  CanStatus send(const CanFrame& f) noexcept override {
    if (d_ == Defect::accepts_len9 && f.len > 8) return CanStatus::ok;
    if (d_ == Defect::counts_invalid && !hal::is_valid(f)) {
      ++extra_tx_;
      return CanStatus::invalid_frame;
    }
    return inner_.send(f);
  }
  CanStatus receive(CanFrame& out) noexcept override {
    const CanStatus s = inner_.receive(out);
    if (s == CanStatus::ok && d_ == Defect::drops_byte && out.len > 0) --out.len;
    return s;
  }
  CanStatus set_filters(std::span<const CanFilter> f) noexcept override {
    const CanStatus s = inner_.set_filters(f);
    if (d_ == Defect::ignores_filters && s == CanStatus::ok) return inner_.set_filters({});  // validates, then accepts all
    return s;
  }
  std::size_t filter_capacity() const noexcept override { return inner_.filter_capacity(); }
  hal::CanState state() const noexcept override { return inner_.state(); }
  hal::CanCounters counters() const noexcept override {
    hal::CanCounters c = inner_.counters();
    c.tx_frames += extra_tx_;
    return c;
  }

 private:
  hal::CanPort& inner_;
  Defect d_;
  std::uint32_t extra_tx_{0};
};

Result run_pair(Defect on_a, Defect on_b) {
  auto bus = std::make_unique<Bus>();
  Defective a{bus->port(0), on_a};
  Defective b{bus->port(1), on_b};
  return hal::conformance::check_can_port_pair(a, b, step, bus.get());
}

// A tick whose start_us does not follow its numbers.
class SkewedTick final : public hal::PeriodTick {
 public:
  hal::TickStatus poll(hal::Tick& out) noexcept override {
    if (!due_) return hal::TickStatus::not_yet;
    due_ = false;
    out.number = n_;
    out.start_us = static_cast<std::uint64_t>(n_) * 1000u + (n_ > 1 ? 1u : 0u);  // 1 us late from period 2
    ++n_;
    return hal::TickStatus::new_period;
  }
  hal::TickStatus wait(hal::Tick& out) noexcept override {
    due_ = true;
    return poll(out);
  }
  std::uint32_t period_us() const noexcept override { return 1000; }

 private:
  std::uint32_t n_{0};
  bool due_{false};
};

}  // namespace

TEST_GROUP(HalConformance){};

TEST(HalConformance, FakeBusPortsConform) {
  const Result r = run_pair(Defect::none, Defect::none);
  if (!r.ok()) FAIL(r.first_failure);
  CHECK(r.checks >= 30);
}

TEST(HalConformance, EachSeededDefectIsFoundAndNamed) {
  struct Case {
    Defect a, b;
    const char* expected;
  };
  const Case cases[] = {
      {Defect::accepts_len9, Defect::none, "send: len > 8 is invalid_frame"},
      {Defect::counts_invalid, Defect::none, "counters: an invalid frame is not counted in tx_frames"},
      {Defect::none, Defect::ignores_filters, "filters: a non-matching frame is not received"},
      {Defect::none, Defect::drops_byte, "receive: the 8-byte standard frame, exact"},
  };
  for (const Case& c : cases) {
    const Result r = run_pair(c.a, c.b);
    CHECK_FALSE(r.ok());
    CHECK(r.first_failure != nullptr);
    STRCMP_EQUAL(c.expected, r.first_failure);
  }
}

TEST(HalConformance, LinuxPeriodicTickConforms) {
  hal::LinuxPeriodicTick tick;
  CHECK(tick.start(5'000));  // 5 ms: long against the checks between two periods
  const Result r = hal::conformance::check_period_tick(tick, 3);
  if (!r.ok()) FAIL(r.first_failure);
}

TEST(HalConformance, ASkewedTickFails) {
  SkewedTick tick;
  const Result r = hal::conformance::check_period_tick(tick, 3);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("Tick::start_us advances by period_us() per period", r.first_failure);
}
