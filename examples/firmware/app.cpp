#include "app.hpp"

namespace {

// SysTick (ARMv6-M / ARMv7-M architecture manuals, B3.3): CSR, RVR, CVR at 0xE000E010.
struct SysTickRegs {
  volatile std::uint32_t CSR;
  volatile std::uint32_t RVR;
  volatile std::uint32_t CVR;
};
constexpr std::uintptr_t kSysTickBase = 0xE000E010u;
constexpr std::uint32_t kCsrEnable = 1u << 0, kCsrTickInt = 1u << 1, kCsrClkSource = 1u << 2;

SysTickRegs& systick() noexcept { return *reinterpret_cast<SysTickRegs*>(kSysTickBase); }

volatile std::uint32_t g_systick_count = 0;

}  // namespace

extern "C" void SysTick_Handler() { g_systick_count = g_systick_count + 1u; }

namespace app {

bool SysTickTick::start(std::uint32_t core_hz, std::uint32_t period_us) noexcept {
  if (period_us == 0 || core_hz % 1'000'000u != 0u) return false;
  const std::uint64_t clocks = static_cast<std::uint64_t>(core_hz / 1'000'000u) * period_us;
  if (clocks < 2 || clocks > 0x0100'0000u) return false;  // RVR is 24 bits
  period_us_ = period_us;
  systick().CSR = 0;
  systick().RVR = static_cast<std::uint32_t>(clocks - 1u);
  systick().CVR = 0;
  g_systick_count = 0;
  reported_ = 0;
  first_ = true;
  started_ = true;
  systick().CSR = kCsrEnable | kCsrTickInt | kCsrClkSource;  // processor clock
  return true;
}

hal::TickStatus SysTickTick::poll(hal::Tick& out) noexcept {
  if (!started_) return hal::TickStatus::error;
  const std::uint32_t count = g_systick_count;  // periods started after period 0
  if (!first_ && count == reported_) return hal::TickStatus::not_yet;
  const std::uint32_t expected = first_ ? 0u : reported_ + 1u;
  out.number = count;
  out.missed = count - expected;
  out.start_us = static_cast<std::uint64_t>(count) * period_us_;
  reported_ = count;
  first_ = false;
  return hal::TickStatus::new_period;
}

hal::TickStatus SysTickTick::wait(hal::Tick& out) noexcept {
  for (;;) {
    __asm__ volatile("cpsid i" ::: "memory");
    const hal::TickStatus s = poll(out);
    if (s != hal::TickStatus::not_yet) {
      __asm__ volatile("cpsie i" ::: "memory");
      return s;
    }
    // WFI wakes on a pending interrupt even with PRIMASK set; the handler runs after cpsie.
    __asm__ volatile("dsb\n\twfi\n\tcpsie i\n\tisb" ::: "memory");
  }
}

hal::SensorStatus ParkedSensor::read(hal::PositionSample& out) noexcept {
  out = hal::PositionSample{};
  out.x = x_;
  out.y = y_;
  out.velocity_valid = true;  // parked: zero velocity, measured
  out.tick = tick_;
  return hal::SensorStatus::ok;
}

hal::ActuatorStatus RecordingActuator::command(const hal::ActuatorCommand& cmd) noexcept {
  last_ = cmd;
  ++commands_;
  return hal::ActuatorStatus::ok;
}

}  // namespace app
