// STM32F405 board support (board.hpp): RCC, GPIO, TIM2, the model vehicle.
#include "board.hpp"

#include "soc.hpp"

namespace board {

using namespace soc;

namespace {

[[nodiscard]] bool wait_bits(std::uint32_t address, std::uint32_t mask, std::uint32_t want,
                             std::uint32_t polls) noexcept {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if ((reg(address) & mask) == want) return true;
  }
  return false;
}

// Written by TIM2_IRQHandler only; read by Tim2Tick (32-bit loads are atomic).
volatile std::uint32_t g_tim2_updates = 0;

}  // namespace

// ------------------------------------------------------------------ clocks

Clocks clock_init(std::uint32_t polls) noexcept {
  Clocks hsi{};  // the reset clock: HSI 16 MHz, no prescaler
  reg(RCC_CR) |= CR_HSEON;
  if (!wait_bits(RCC_CR, CR_HSERDY, CR_HSERDY, polls)) {
    reg(RCC_CR) &= ~CR_HSEON;
    hsi.status = ClockStatus::hse_timeout;
    return hsi;
  }
  // Voltage scale 1 (the reset value on the F405, written anyway) for 168 MHz.
  reg(RCC_APB1ENR) |= APB1ENR_PWREN;
  reg(PWR_CR) |= PWR_CR_VOS;
  // VCO in = 8 MHz / 8 = 1 MHz, VCO = 336 MHz, SYSCLK = 336 / 2 = 168, USB = 336 / 7 = 48.
  reg(RCC_PLLCFGR) = pllcfgr(8, 336, 2, 7);
  reg(RCC_CR) |= CR_PLLON;
  if (!wait_bits(RCC_CR, CR_PLLRDY, CR_PLLRDY, polls)) {
    reg(RCC_CR) &= ~(CR_PLLON | CR_HSEON);
    hsi.status = ClockStatus::pll_timeout;
    return hsi;
  }
  // 5 wait states at 168 MHz and 2.7..3.6 V (RM0090 table 10), before switching.
  reg(FLASH_ACR) = ACR_LATENCY_5WS | ACR_PRFTEN | ACR_ICEN | ACR_DCEN;
  reg(RCC_CFGR) = CFGR_HPRE_div1 | CFGR_PPRE1_div4 | CFGR_PPRE2_div2;
  reg(RCC_CFGR) = (reg(RCC_CFGR) & ~CFGR_SW_mask) | CFGR_SW_PLL;
  if (!wait_bits(RCC_CFGR, CFGR_SWS_mask, CFGR_SWS_PLL, polls)) {
    reg(RCC_CFGR) = 0;  // back to HSI, no prescalers
    reg(RCC_CR) &= ~(CR_PLLON | CR_HSEON);
    hsi.status = ClockStatus::switch_timeout;
    return hsi;
  }
  return Clocks{ClockStatus::ok, 168'000'000, 42'000'000, 84'000'000};
}

void can_pins_init() noexcept {
  reg(RCC_AHB1ENR) |= AHB1ENR_GPIOBEN;
  reg(RCC_APB1ENR) |= APB1ENR_CAN1EN;
  const std::uint32_t readback = reg(RCC_APB1ENR);  // errata 2.1.x: delay after an RCC enable
  static_cast<void>(readback);
  constexpr std::uint32_t rx = 8, tx = 9;
  const std::uint32_t two = (3u << (2 * rx)) | (3u << (2 * tx));
  reg(GPIOB + GPIO_AFRH) = (reg(GPIOB + GPIO_AFRH) & ~((0xFu << 4 * (rx - 8)) | (0xFu << 4 * (tx - 8)))) |
                           (AF9_CAN1 << 4 * (rx - 8)) | (AF9_CAN1 << 4 * (tx - 8));
  reg(GPIOB + GPIO_OSPEEDR) = (reg(GPIOB + GPIO_OSPEEDR) & ~two) | (GPIO_SPEED_HIGH << 2 * rx) |
                              (GPIO_SPEED_HIGH << 2 * tx);
  reg(GPIOB + GPIO_PUPDR) = (reg(GPIOB + GPIO_PUPDR) & ~two) | (GPIO_PULL_UP << 2 * rx);
  reg(GPIOB + GPIO_MODER) = (reg(GPIOB + GPIO_MODER) & ~two) | (GPIO_MODE_AF << 2 * rx) | (GPIO_MODE_AF << 2 * tx);
}

// ------------------------------------------------------------------ TIM2 tick

std::uint32_t tim2_updates() noexcept { return g_tim2_updates; }

bool Tim2Tick::start(std::uint32_t timer_hz, std::uint32_t period_us) noexcept {
  if (period_us == 0 || timer_hz < 1'000'000u || timer_hz % 1'000'000u != 0u) return false;
  period_us_ = period_us;
  reported_ = 0;
  first_ = true;
  reg(RCC_APB1ENR) |= APB1ENR_TIM2EN;
  const std::uint32_t readback = reg(RCC_APB1ENR);
  static_cast<void>(readback);
  reg(TIM2 + TIM_CR1) = CR1_URS;                     // only overflows raise the interrupt
  reg(TIM2 + TIM_PSC) = timer_hz / 1'000'000u - 1u;  // 1 MHz count
  reg(TIM2 + TIM_ARR) = period_us - 1u;              // 32-bit counter: any period fits
  reg(TIM2 + TIM_CNT) = 0;
  reg(TIM2 + TIM_EGR) = EGR_UG;                      // load PSC now (URS: no interrupt)
  reg(TIM2 + TIM_SR) = 0;
  g_tim2_updates = 0;
  reg(TIM2 + TIM_DIER) = DIER_UIE;
  reg8(NVIC_IPR0 + IRQ_TIM2) = 0x80u;                // middle priority
  reg(NVIC_ISER0 + 4u * (IRQ_TIM2 / 32u)) = 1u << (IRQ_TIM2 % 32u);
  reg(TIM2 + TIM_CR1) = CR1_URS | CR1_CEN;
  started_ = true;
  return true;
}

hal::TickStatus Tim2Tick::poll(hal::Tick& out) noexcept {
  if (!started_) return hal::TickStatus::error;
  const std::uint32_t updates = g_tim2_updates;  // periods started after period 0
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
    // WFI wakes on a pending interrupt even while PRIMASK masks it; the handler runs
    // once interrupts are enabled again.
    __asm__ volatile("dsb\n\twfi\n\tcpsie i\n\tisb" ::: "memory");
  }
}

// ------------------------------------------------------------------ model vehicle

hal::ActuatorStatus ModelActuator::command(const hal::ActuatorCommand& cmd) noexcept {
  if (cmd.mode != hal::ActuatorCommand::Mode::accel_rate) return hal::ActuatorStatus::unsupported;
  last_ = cmd;
  ++commands_;
  Unicycle& p = plant_;
  p.x = p.x.plus(fx::mul<30>(fx::mul<16>(p.v, p.c), dt_));
  p.y = p.y.plus(fx::mul<30>(fx::mul<16>(p.v, p.s), dt_));
  p.v = p.v + fx::mul<16>(cmd.v_dot, dt_);
  // Rotate (c, s) by dpsi = omega dt (first order), then pull it back to unit length:
  // k = (3 - |u|^2) / 2 ~ 1 / |u| near |u| = 1.
  const fx::Coef dpsi = fx::mul<30>(cmd.omega, dt_);
  const fx::Unit c1 = p.c - fx::mul<30>(p.s, dpsi);
  const fx::Unit s1 = p.s + fx::mul<30>(p.c, dpsi);
  const fx::Coef n = fx::mul<30>(c1, c1) + fx::mul<30>(s1, s1);
  const fx::Coef k = fx::Coef::from_raw(static_cast<std::int32_t>(((std::int64_t{3} << 30) - n.raw) >> 1));
  p.c = fx::mul<30>(c1, k);
  p.s = fx::mul<30>(s1, k);
  return hal::ActuatorStatus::ok;
}

hal::SensorStatus ModelSensor::read(hal::PositionSample& out) noexcept {
  out = hal::PositionSample{};
  out.x = plant_.x;
  out.y = plant_.y;
  out.vx = fx::mul<16>(plant_.v, plant_.c);
  out.vy = fx::mul<16>(plant_.v, plant_.s);
  out.velocity_valid = true;
  out.tick = tick_;
  return hal::SensorStatus::ok;
}

}  // namespace board

// The TIM2 update interrupt (vector 16 + 28): acknowledge and count.
extern "C" void TIM2_IRQHandler() {
  using namespace board::soc;
  reg(TIM2 + TIM_SR) = ~SR_UIF;  // rc_w0: write 0 to clear UIF only
  board::g_tim2_updates = board::g_tim2_updates + 1u;
  __asm__ volatile("dsb" ::: "memory");  // the clear reaches TIM2 before the return
}
