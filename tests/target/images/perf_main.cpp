// Instruction counts of the core's hot calls, measured bare (no golden adapter around
// the call): the controller's inputs come from the recorded closed-loop sets, the maths
// functions' from a seeded xorshift with log-uniform magnitudes (every scale equally
// often, as the golden generator draws them); all are decoded before the measured region, so each figure is exactly the instructions of one call, from the
// argument set-up to the return (see target.hpp for what a region counts). Printed as
// "instr <what>: min/mean/max over N calls" for docs/performance.md; the ctest runs the
// image twice and requires identical lines (repeatability).
#include <cstddef>
#include <cstdint>

#include "control/slot.hpp"
#include "control/vehicle_controller.hpp"
#include "fixed/fixed.hpp"
#include "fixed/fixed_math.hpp"
#include "golden/generated.hpp"
#include "golden/golden.hpp"
#include "golden/ops_control.hpp"
#include "golden/ops_node.hpp"
#include "target.hpp"

namespace {

struct Stats {
  std::uint32_t n = 0, min = 0xFFFFFFFFU, max = 0;
  std::uint32_t sum = 0;
  void add(std::uint32_t v) noexcept {
    ++n;
    sum += v;
    if (v < min) min = v;
    if (v > max) max = v;
  }
};

void print(const char* what, const Stats& s) {
  target::write("instr ");
  target::write(what);
  target::write(": min ");
  target::write_u(s.min);
  target::write(" mean ");
  target::write_u(s.n == 0 ? 0U : s.sum / s.n);
  target::write(" max ");
  target::write_u(s.max);
  target::write(" over ");
  target::write_u(s.n);
  target::write(" calls\n");
}

const golden::Set* find(const golden::Set* sets, std::size_t n, const char* name) {
  for (std::size_t i = 0; i < n; ++i) {
    if (golden::same_name(sets[i].name, name)) return &sets[i];
  }
  target::write("perf: no recorded set ");
  target::write(name);
  target::write("\n");
  target::fail("recorded set missing", __FILE__, __LINE__);
  return nullptr;
}

const golden::Word* vec(const golden::Set& s, std::uint32_t k) {
  return s.data + k * (std::size_t{s.n_in} + s.n_out);
}

// Keeps results alive so the measured calls are not optimised away.
volatile std::int32_t g_sink = 0;

// xorshift32, log-uniform magnitude in [0, 2^31), random sign.
std::uint32_t g_rng = 20261213U;
fx::Q<16> draw() noexcept {
  g_rng ^= g_rng << 13;
  g_rng ^= g_rng >> 17;
  g_rng ^= g_rng << 5;
  const std::uint32_t bits = g_rng;
  const std::uint32_t nb = (bits >> 24) % 32U;  // significant bits
  const auto m = static_cast<std::int32_t>((bits * 2654435761U) & ((1U << nb) - 1U));
  return fx::Q<16>::from_raw((bits & 1U) != 0 ? -m : m);
}

constexpr std::uint32_t kCalls = 200;

template <class F>
void unary_q16(const char* what, F f) {
  Stats st;
  for (std::uint32_t k = 0; k < kCalls; ++k) {
    const fx::Q<16> a = draw();
    const std::uint32_t t = target::instr_begin();
    const std::int32_t r = f(a);
    st.add(target::instr_end(t));
    g_sink = r;
  }
  print(what, st);
}

template <class F>
void binary_q16(const char* what, F f) {
  Stats st;
  for (std::uint32_t k = 0; k < kCalls; ++k) {
    const fx::Q<16> a = draw();
    const fx::Q<16> b = draw();
    const std::uint32_t t = target::instr_begin();
    const std::int32_t r = f(a, b);
    st.add(target::instr_end(t));
    g_sink = r;
  }
  print(what, st);
}

// [[gnu::noinline]] wrappers: one real call each, as the node would make it.
[[gnu::noinline]] std::int32_t call_sqrt(fx::Q<16> a) noexcept { return fx::sqrt(a).raw; }
[[gnu::noinline]] std::int32_t call_recip(fx::Q<16> a) noexcept { return fx::recip(a).raw; }
[[gnu::noinline]] std::int32_t call_mul(fx::Q<16> a, fx::Q<16> b) noexcept { return (a * b).raw; }
[[gnu::noinline]] std::int32_t call_div(fx::Q<16> a, fx::Q<16> b) noexcept { return fx::div(a, b).raw; }
[[gnu::noinline]] std::int32_t call_hypot(fx::Q<16> a, fx::Q<16> b) noexcept { return fx::hypot(a, b).raw; }
[[gnu::noinline]] std::int32_t call_atan2(fx::Q<16> a, fx::Q<16> b) noexcept { return fx::atan2(a, b).raw; }
[[gnu::noinline]] std::int32_t call_unit(fx::Q<16> a, fx::Q<16> b) noexcept { return fx::unit_vector(a, b).cos.raw; }

void vehicle_controller(const char* set_name, const char* what, void (*reset)() noexcept) {
  const golden::Set* s = find(golden::generated::kControlSets, golden::generated::kControlSetCount, set_name);
  if (s == nullptr) return;
  reset();
  Stats st;
  for (std::uint32_t k = 0; k < s->count; ++k) {
    const fc::ControllerInput in = golden::Codec<fc::ControllerInput>::get(vec(*s, k));
    const std::uint32_t t = target::instr_begin();
    const fc::ControllerOutput out = golden::control::Fixtures::vc.step(in);
    st.add(target::instr_end(t));
    // Same inputs and state as the golden run, so the outputs must match it too.
    golden::Word got[golden::kMaxWords] = {};
    golden::Codec<fc::ControllerOutput>::put(got, out);
    for (std::size_t i = 0; i < s->n_out; ++i) TARGET_CHECK(got[i] == vec(*s, k)[s->n_in + i]);
  }
  print(what, st);
}

/// One control period of each node of the V1 -> V2 chain (golden/ops_node.hpp), over
/// 200 periods of the closed loop: the whole application per period (sensor, frames
/// in, law, actuator, frames out), and the fake bus's delivery.
void node_chain() {
  using golden::node::Chain;
  Chain::reset();
  Stats lead;
  Stats follower;
  Stats bus;
  for (std::uint32_t k = 0; k < 200; ++k) {
    Chain::sensor[0].tick = k;
    Chain::sensor[1].tick = k;
    Chain::sensor[0].prepare();  // the plant model's trig, outside the node's period
    Chain::sensor[1].prepare();
    std::uint32_t t = target::instr_begin();
    const fnode::StepReport& r1 = Chain::n1->step(hal::Tick{k, 0, 0});
    lead.add(target::instr_end(t));
    t = target::instr_begin();
    const fnode::StepReport& r2 = Chain::n2->step(hal::Tick{k, 0, 0});
    follower.add(target::instr_end(t));
    t = target::instr_begin();
    Chain::bus->step();
    bus.add(target::instr_end(t));
    TARGET_CHECK(r1.mode == proto::Mode::normal);
    TARGET_CHECK(k == 0 || r2.mode == proto::Mode::normal);
    Chain::plant[0].step(Chain::actuator[0].last, Chain::kCfg1.controller.period);
    Chain::plant[1].step(Chain::actuator[1].last, Chain::kCfg2.controller.period);
  }
  print("VehicleNode::step V1 (lead on the reference)", lead);
  print("VehicleNode::step V2 (follower, frames from V1)", follower);
  print("FakeBus::step (3 ports)", bus);
  target::write("perf: sizeof(fnode::VehicleNode) = ");
  target::write_u(sizeof(fnode::VehicleNode));
  target::write(" bytes, sizeof(fnode::NodeConfig) = ");
  target::write_u(sizeof(fnode::NodeConfig));
  target::write(" bytes\n");
}

}  // namespace

int main() {
  unary_q16("fx::sqrt<16>", call_sqrt);
  unary_q16("fx::recip<16>", call_recip);
  binary_q16("Q16 a*b", call_mul);
  binary_q16("fx::div<16>", call_div);
  binary_q16("fx::hypot<16>", call_hypot);
  binary_q16("fx::atan2<16>", call_atan2);
  binary_q16("fx::unit_vector<16>", call_unit);
  {
    fc::SlotTrajectory slot;
    TARGET_CHECK(slot.configure(golden::control::kReference, {fx::Dist::from_raw(6554), fx::Dist::from_raw(-6554)}) ==
                 fc::ReferenceError::Ok);
    Stats jump, next;
    for (std::uint32_t n = 0; n < 200; ++n) {  // every sample a jump: the closed form
      const std::uint32_t t = target::instr_begin();
      const fc::SlotSample r = slot.sample(n * 997U);
      jump.add(target::instr_end(t));
      g_sink = r.axis[0].v.raw;
    }
    print("fc::SlotTrajectory::sample jump (2 axes)", jump);
    static_cast<void>(slot.sample(199999U));
    for (std::uint32_t n = 0; n < 200; ++n) {  // consecutive ticks: the recurrence
      const std::uint32_t t = target::instr_begin();
      const fc::SlotSample r = slot.sample(200000U + n);
      next.add(target::instr_end(t));
      g_sink = r.axis[0].v.raw;
    }
    print("fc::SlotTrajectory::sample next tick (2 axes)", next);
  }
  vehicle_controller("VehicleController lf/measured closed loop", "VehicleController::step lf/measured",
                     &golden::control::Fixtures::reset_vc<fc::Law::LeaderFollower, fc::RateSource::Measured>);
  vehicle_controller("VehicleController lf/luenberger closed loop", "VehicleController::step lf/luenberger",
                     &golden::control::Fixtures::reset_vc<fc::Law::LeaderFollower, fc::RateSource::Luenberger>);
  vehicle_controller("VehicleController ratefree/passive closed loop", "VehicleController::step ratefree/passive",
                     &golden::control::Fixtures::reset_vc<fc::Law::RateFree, fc::RateSource::PassiveFilter>);
  node_chain();
  target::write("perf: sizeof(fc::VehicleController) = ");
  target::write_u(sizeof(fc::VehicleController));
  target::write(" bytes\n");
  return target::failures() == 0 ? 0 : 1;
}
