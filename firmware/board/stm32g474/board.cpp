#include "board.hpp"

#include "soc.hpp"

namespace board {

using namespace soc;

namespace {

[[nodiscard]] bool wait_bits(std::uint32_t address, std::uint32_t mask, std::uint32_t want, std::uint32_t polls) noexcept {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if ((reg(address) & mask) == want) return true;
  }
  return false;
}

// Written by TIM2_IRQHandler only; read by Tim2Tick (32-bit loads are atomic).
volatile std::uint32_t g_tim2_updates = 0;

}  // namespace

Clocks clock_init(std::uint32_t polls) noexcept {
  Clocks hsi{};
  reg(RCC_CR) |= CR_HSEON;
  if (!wait_bits(RCC_CR, CR_HSERDY, CR_HSERDY, polls)) {
    reg(RCC_CR) &= ~CR_HSEON;
    hsi.status = ClockStatus::hse_timeout;
    return hsi;
  }
  // Range 1 boost mode (R1MODE = 0) for more than 150 MHz (RM0440 §6.1.5).
  reg(RCC_APB1ENR1) |= APB1ENR1_PWREN;
  reg(PWR_CR5) &= ~PWR_CR5_R1MODE;
  // VCO in = 24 MHz / 6 = 4 MHz, VCO = 4 x 85 = 340 MHz, SYSCLK = 340 / 2 = 170 MHz.
  reg(RCC_PLLCFGR) = pllcfgr_hse(6, 85);
  reg(RCC_CR) |= CR_PLLON;
  if (!wait_bits(RCC_CR, CR_PLLRDY, CR_PLLRDY, polls)) {
    reg(RCC_CR) &= ~(CR_PLLON | CR_HSEON);
    hsi.status = ClockStatus::pll_timeout;
    return hsi;
  }
  // 4 wait states at 170 MHz in boost mode (RM0440 table 9), before switching.
  reg(FLASH_ACR) = ACR_LATENCY_4WS | ACR_PRFTEN | ACR_ICEN | ACR_DCEN;
  // Switch with AHB /2 first, then /1 (the 1 us intermediate step of RM0440 §7.2.7
  // for a clock above 80 MHz).
  reg(RCC_CFGR) = (reg(RCC_CFGR) & ~CFGR_HPRE_mask) | CFGR_HPRE_div2;
  reg(RCC_CFGR) = (reg(RCC_CFGR) & ~CFGR_SW_mask) | CFGR_SW_PLL;
  if (!wait_bits(RCC_CFGR, CFGR_SWS_mask, CFGR_SWS_PLL, polls)) {
    reg(RCC_CFGR) = 0x1u;  // SW = HSI16, no prescalers
    reg(RCC_CR) &= ~(CR_PLLON | CR_HSEON);
    hsi.status = ClockStatus::switch_timeout;
    return hsi;
  }
  for (std::uint32_t i = 0; i < 100u; ++i) __asm__ volatile("nop");  // > 1 us at 85 MHz
  reg(RCC_CFGR) = reg(RCC_CFGR) & ~CFGR_HPRE_mask;
  return Clocks{ClockStatus::ok, 170'000'000, 170'000'000, 170'000'000};
}

void can_pins_init() noexcept {
  reg(RCC_AHB2ENR) |= AHB2ENR_GPIOAEN;
  reg(RCC_CCIPR) = (reg(RCC_CCIPR) & ~CCIPR_FDCANSEL_mask) | CCIPR_FDCANSEL_PCLK1;
  reg(RCC_APB1ENR1) |= APB1ENR1_FDCANEN;
  const std::uint32_t readback = reg(RCC_APB1ENR1);  // the enable takes effect before the next access
  static_cast<void>(readback);
  constexpr std::uint32_t rx = 11, tx = 12;
  reg(GPIOA + GPIO_MODER) = (reg(GPIOA + GPIO_MODER) & ~((0x3u << (2 * rx)) | (0x3u << (2 * tx)))) |
                            (GPIO_MODE_AF << (2 * rx)) | (GPIO_MODE_AF << (2 * tx));
  reg(GPIOA + GPIO_OSPEEDR) |= GPIO_SPEED_HIGH << (2 * tx);
  reg(GPIOA + GPIO_PUPDR) = (reg(GPIOA + GPIO_PUPDR) & ~(0x3u << (2 * rx))) | (GPIO_PULL_UP << (2 * rx));
  reg(GPIOA + GPIO_AFRH) = (reg(GPIOA + GPIO_AFRH) & ~((0xFu << (4 * (rx - 8))) | (0xFu << (4 * (tx - 8))))) |
                           (AF9_FDCAN1 << (4 * (rx - 8))) | (AF9_FDCAN1 << (4 * (tx - 8)));
}

bool Tim2Tick::start(std::uint32_t timer_hz, std::uint32_t period_us) noexcept {
  if (period_us == 0 || timer_hz < 1'000'000u || timer_hz % 1'000'000u != 0u) return false;
  period_us_ = period_us;
  reported_ = 0;
  first_ = true;
  reg(RCC_APB1ENR1) |= APB1ENR1_TIM2EN;
  const std::uint32_t readback = reg(RCC_APB1ENR1);
  static_cast<void>(readback);
  reg(TIM2 + TIM_CR1) = CR1_URS;
  reg(TIM2 + TIM_PSC) = timer_hz / 1'000'000u - 1u;  // 1 MHz count
  reg(TIM2 + TIM_ARR) = period_us - 1u;
  reg(TIM2 + TIM_CNT) = 0;
  reg(TIM2 + TIM_EGR) = EGR_UG;
  reg(TIM2 + TIM_SR) = 0;
  g_tim2_updates = 0;
  reg(TIM2 + TIM_DIER) = DIER_UIE;
  reg8(NVIC_IPR0 + IRQ_TIM2) = 0x80u;
  reg(NVIC_ISER0 + 4u * (IRQ_TIM2 / 32u)) = 1u << (IRQ_TIM2 % 32u);
  reg(TIM2 + TIM_CR1) = CR1_URS | CR1_CEN;
  started_ = true;
  return true;
}

hal::TickStatus Tim2Tick::poll(hal::Tick& out) noexcept {
  if (!started_) return hal::TickStatus::error;
  const std::uint32_t updates = g_tim2_updates;
  if (!first_ && updates == reported_) return hal::TickStatus::not_yet;
  const std::uint32_t expected = first_ ? 0u : reported_ + 1u;
  out.number = updates;
  out.missed = updates - expected;
  out.start_us = static_cast<std::uint64_t>(updates) * period_us_;
  reported_ = updates;
  first_ = false;
  return hal::TickStatus::new_period;
}

hal::TickStatus Tim2Tick::wait(hal::Tick& out) noexcept {
  for (;;) {
    __asm__ volatile("cpsid i" ::: "memory");
    const hal::TickStatus s = poll(out);
    if (s != hal::TickStatus::not_yet) {
      __asm__ volatile("cpsie i" ::: "memory");
      return s;
    }
    __asm__ volatile("dsb\n\twfi\n\tcpsie i\n\tisb" ::: "memory");
  }
}

hal::SensorStatus ParkedSensor::read(hal::PositionSample& out) noexcept {
  out = hal::PositionSample{};
  out.x = x_;
  out.y = y_;
  out.velocity_valid = true;
  out.tick = tick_;
  return hal::SensorStatus::ok;
}

hal::ActuatorStatus RecordingActuator::command(const hal::ActuatorCommand& cmd) noexcept {
  last_ = cmd;
  ++commands_;
  return hal::ActuatorStatus::ok;
}

}  // namespace board

extern "C" void TIM2_IRQHandler() {
  board::soc::reg(board::soc::TIM2 + board::soc::TIM_SR) = 0;  // acknowledge UIF
  board::g_tim2_updates = board::g_tim2_updates + 1u;
}
