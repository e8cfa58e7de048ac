// STM32F405 (e.g. a NUCLEO/Discovery-class board with a CAN transceiver on PB8/PB9):
// the reset clock (HSI 16 MHz, no PLL set-up, to keep the example short) and the
// project's bxCAN driver (formation::hal_stm32f4) on CAN1 at 500 kbit/s.
#include <cstdint>

#include "boards/board.hpp"
#include "hal/stm32f4/bxcan.hpp"

namespace {

constexpr std::uint32_t kHsiHz = 16'000'000;
// RM0090 §7.3 (RCC at 0x40023800) and §8.4 (GPIOB at 0x40020400).
constexpr std::uintptr_t kRccAhb1enr = 0x40023800u + 0x30u, kRccApb1enr = 0x40023800u + 0x40u;
constexpr std::uintptr_t kGpiobModer = 0x40020400u + 0x00u, kGpiobPupdr = 0x40020400u + 0x0Cu,
                         kGpiobAfrh = 0x40020400u + 0x24u;

volatile std::uint32_t& reg(std::uintptr_t a) noexcept { return *reinterpret_cast<volatile std::uint32_t*>(a); }

hal::stm32f4::Mmio g_can_io{hal::stm32f4::bxcan::CAN1_BASE};
hal::stm32f4::Can1 g_can{g_can_io};

}  // namespace

namespace board {

std::uint32_t core_hz() noexcept { return kHsiHz; }

hal::CanPort& can_port() noexcept { return g_can; }

hal::CanStatus can_start() noexcept {
  reg(kRccAhb1enr) = reg(kRccAhb1enr) | (1u << 1);   // GPIOBEN
  reg(kRccApb1enr) = reg(kRccApb1enr) | (1u << 25);  // CAN1EN
  // PB8 = CAN1_RX, PB9 = CAN1_TX: alternate function 9, pull-up on RX.
  reg(kGpiobModer) = (reg(kGpiobModer) & ~(0xFu << 16)) | (0xAu << 16);
  reg(kGpiobPupdr) = (reg(kGpiobPupdr) & ~(0x3u << 16)) | (0x1u << 16);
  reg(kGpiobAfrh) = (reg(kGpiobAfrh) & ~0xFFu) | 0x99u;
  hal::stm32f4::BxCanConfig cfg{};
  cfg.pclk_hz = kHsiHz;  // APB1 undivided at reset
  cfg.bitrate = 500'000;
  return g_can.init(cfg);
}

}  // namespace board
