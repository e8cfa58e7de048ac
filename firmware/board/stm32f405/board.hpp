// STM32F405 board support of the formation image (docs/board.md): clock tree, CAN pins,
// the TIM2 control-period tick and the board's position sensor and actuator. Errors are
// values; nothing allocates; no floating point.
#pragma once

#include <cstdint>

#include "fixed/fixed.hpp"
#include "hal/actuator.hpp"
#include "hal/clock.hpp"
#include "hal/position_sensor.hpp"

namespace board {

// ------------------------------------------------------------------ clocks
enum class ClockStatus : std::uint8_t {
  ok = 0,         ///< HSE 8 MHz -> PLL -> 168 MHz, AHB 168, APB1 42, APB2 84 MHz
  hse_timeout,    ///< HSERDY never set (no crystal): still on HSI 16 MHz, all buses 16 MHz
  pll_timeout,    ///< PLLRDY never set: still on HSI 16 MHz
  switch_timeout, ///< SWS did not report the PLL: still on HSI 16 MHz (prescalers reset)
};

struct Clocks {
  ClockStatus status{ClockStatus::hse_timeout};
  std::uint32_t sysclk_hz{16'000'000};
  std::uint32_t apb1_hz{16'000'000};      ///< PCLK1: bxCAN
  std::uint32_t apb1_timer_hz{16'000'000};  ///< TIM2..7: PCLK1, x2 when APB1 is divided
};

/// HSE (8 MHz crystal) -> PLL (M 8, N 336, P 2, Q 7) -> SYSCLK 168 MHz, flash 5 wait
/// states, APB1 /4 = 42 MHz (the bxCAN driver's default pclk), APB2 /2 = 84 MHz. Every
/// wait is bounded by `polls` reads; on a timeout the chip stays on the reset clock
/// (HSI 16 MHz, no bus divided) and the result says so, with the frequencies in force.
[[nodiscard]] Clocks clock_init(std::uint32_t polls = 200'000) noexcept;

/// RCC enable of GPIOB and CAN1, PB8 = CAN1_RX, PB9 = CAN1_TX in AF9 (pull-up on RX).
void can_pins_init() noexcept;

// ------------------------------------------------------------------ the control-period tick
/// hal::PeriodTick on TIM2's update interrupt (IRQ 28). The interrupt only counts
/// updates; poll() turns the count into period numbers (period 0 starts at start()),
/// wait() sleeps in WFI with interrupts masked around the check, so an update between
/// the check and the WFI still wakes it (no lost wake-up).
class Tim2Tick final : public hal::PeriodTick {
 public:
  Tim2Tick() noexcept = default;
  /// Programs PSC/ARR for `period_us` from `timer_hz` (the APB1 timer clock), enables the
  /// update interrupt and starts the counter. Returns false (nothing started) when the
  /// period cannot be made exactly (timer_hz not a multiple of 1 MHz, period 0).
  [[nodiscard]] bool start(std::uint32_t timer_hz, std::uint32_t period_us) noexcept;
  [[nodiscard]] hal::TickStatus poll(hal::Tick& out) noexcept override;
  [[nodiscard]] hal::TickStatus wait(hal::Tick& out) noexcept override;
  [[nodiscard]] std::uint32_t period_us() const noexcept override { return period_us_; }

 private:
  std::uint32_t period_us_{0};
  std::uint32_t reported_{0};  // updates already turned into periods
  bool first_{true};
  bool started_{false};
};

/// Update events counted by TIM2_IRQHandler since start() (wraps at 2^32).
[[nodiscard]] std::uint32_t tim2_updates() noexcept;

// ------------------------------------------------------------------ sensor and actuator
/// Board-specific stand-in for the vehicle: this board (a bare STM32F405 with a CAN
/// transceiver) has no odometry and no drive, so the image closes the loop through an
/// on-chip fixed-point unicycle (x' = v cos psi, y' = v sin psi, psi' = omega,
/// v' = v_dot; forward Euler over the control period). The heading is kept as a unit
/// vector (c, s), rotated by omega dt to first order and renormalised each step with
/// one Newton step of 1/sqrt, so no trigonometry is linked (fx::sincos alone would be
/// 2 KB of flash). The actuator integrates each command once; the sensor reports the
/// model's state as a fresh sample per period. A real vehicle replaces both with its
/// drivers (e.g. CAN frames on CAN2, or encoders and PWM).
struct Unicycle {
  fx::Pos x{}, y{};
  fx::Unit c{fx::Unit::from_raw(1 << 30)}, s{};  ///< cos psi, sin psi
  fx::Vel v{};
};

class ModelActuator final : public hal::Actuator {
 public:
  ModelActuator(Unicycle& plant, fx::Coef dt) noexcept : plant_(plant), dt_(dt) {}
  [[nodiscard]] hal::ActuatorStatus command(const hal::ActuatorCommand& cmd) noexcept override;
  [[nodiscard]] const hal::ActuatorCommand& last() const noexcept { return last_; }
  [[nodiscard]] std::uint32_t commands() const noexcept { return commands_; }

 private:
  Unicycle& plant_;
  fx::Coef dt_;
  hal::ActuatorCommand last_{};
  std::uint32_t commands_{0};
};

class ModelSensor final : public hal::PositionSensor {
 public:
  explicit ModelSensor(const Unicycle& plant) noexcept : plant_(plant) {}
  /// The tick the next sample belongs to (set by the loop before each step).
  void set_tick(std::uint32_t tick) noexcept { tick_ = tick; }
  [[nodiscard]] hal::SensorStatus read(hal::PositionSample& out) noexcept override;

 private:
  const Unicycle& plant_;
  std::uint32_t tick_{0};
};

}  // namespace board

/// TIM2's update interrupt (vector 16 + 28, board.cpp).
extern "C" void TIM2_IRQHandler();
