// STM32G474 register addresses and bits the board image uses (RM0440 Rev 4; PM0214 for
// the Cortex-M4 core registers). Own definitions, no vendor headers; the FDCAN registers
// stay in hal/stm32g4/fdcan_regs.hpp.
#pragma once

#include <cstdint>

namespace board::soc {

[[nodiscard]] inline volatile std::uint32_t& reg(std::uint32_t address) noexcept {
  // Deviation (intentional): integer-to-pointer cast is how MMIO is reached.
  return *reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(address));
}
[[nodiscard]] inline volatile std::uint8_t& reg8(std::uint32_t address) noexcept {
  return *reinterpret_cast<volatile std::uint8_t*>(static_cast<std::uintptr_t>(address));
}

// ------------------------------------------------------------------ RCC (§7.4), 0x40021000
inline constexpr std::uint32_t RCC = 0x40021000u;
inline constexpr std::uint32_t RCC_CR = RCC + 0x00u;
inline constexpr std::uint32_t RCC_CFGR = RCC + 0x08u;
inline constexpr std::uint32_t RCC_PLLCFGR = RCC + 0x0Cu;
inline constexpr std::uint32_t RCC_AHB2ENR = RCC + 0x4Cu;
inline constexpr std::uint32_t RCC_APB1ENR1 = RCC + 0x58u;
inline constexpr std::uint32_t RCC_CCIPR = RCC + 0x88u;
inline constexpr std::uint32_t CR_HSION = 1u << 8, CR_HSIRDY = 1u << 10, CR_HSEON = 1u << 16, CR_HSERDY = 1u << 17,
                               CR_PLLON = 1u << 24, CR_PLLRDY = 1u << 25;
/// PLLCFGR: source HSE (3), M (/1..16), N (8..127), R enabled with /2.
[[nodiscard]] constexpr std::uint32_t pllcfgr_hse(std::uint32_t m, std::uint32_t n) noexcept {
  return 0x3u | (((m - 1u) & 0xFu) << 4) | ((n & 0x7Fu) << 8) | (1u << 24) /* PLLREN, PLLR = /2 */;
}
inline constexpr std::uint32_t CFGR_SW_mask = 0x3u, CFGR_SW_PLL = 0x3u, CFGR_SWS_mask = 0x3u << 2,
                               CFGR_SWS_PLL = 0x3u << 2;
inline constexpr std::uint32_t CFGR_HPRE_mask = 0xFu << 4, CFGR_HPRE_div2 = 0x8u << 4;  // /1 = 0
inline constexpr std::uint32_t AHB2ENR_GPIOAEN = 1u << 0;
inline constexpr std::uint32_t APB1ENR1_TIM2EN = 1u << 0, APB1ENR1_FDCANEN = 1u << 25, APB1ENR1_PWREN = 1u << 28;
inline constexpr std::uint32_t CCIPR_FDCANSEL_mask = 0x3u << 24, CCIPR_FDCANSEL_PCLK1 = 0x2u << 24;

// ------------------------------------------------------------------ PWR (§6.4), FLASH (§3.7)
inline constexpr std::uint32_t PWR_CR5 = 0x40007080u;
inline constexpr std::uint32_t PWR_CR5_R1MODE = 1u << 8;  // 0 = range 1 boost mode (needed above 150 MHz)
inline constexpr std::uint32_t FLASH_ACR = 0x40022000u;
inline constexpr std::uint32_t ACR_LATENCY_4WS = 4u, ACR_LATENCY_mask = 0xFu, ACR_PRFTEN = 1u << 8,
                               ACR_ICEN = 1u << 9, ACR_DCEN = 1u << 10;

// ------------------------------------------------------------------ GPIOA (§9.4), 0x48000000
inline constexpr std::uint32_t GPIOA = 0x48000000u;
inline constexpr std::uint32_t GPIO_MODER = 0x00u, GPIO_OSPEEDR = 0x08u, GPIO_PUPDR = 0x0Cu, GPIO_AFRH = 0x24u;
inline constexpr std::uint32_t GPIO_MODE_AF = 0x2u, GPIO_SPEED_HIGH = 0x2u, GPIO_PULL_UP = 0x1u;
inline constexpr std::uint32_t AF9_FDCAN1 = 9u;

// ------------------------------------------------------------------ TIM2 (§29.5), 0x40000000, 32-bit
inline constexpr std::uint32_t TIM2 = 0x40000000u;
inline constexpr std::uint32_t TIM_CR1 = 0x00u, TIM_DIER = 0x0Cu, TIM_SR = 0x10u, TIM_EGR = 0x14u, TIM_CNT = 0x24u,
                               TIM_PSC = 0x28u, TIM_ARR = 0x2Cu;
inline constexpr std::uint32_t CR1_CEN = 1u << 0, CR1_URS = 1u << 2, DIER_UIE = 1u << 0, EGR_UG = 1u << 0;

// ------------------------------------------------------------------ interrupt numbers (RM0440 table 97)
inline constexpr std::uint32_t IRQ_FDCAN1_IT0 = 21, IRQ_FDCAN1_IT1 = 22, IRQ_TIM2 = 28, IRQ_FMAC = 101;
inline constexpr std::uint32_t irq_count = 102;  // 0..101 on the STM32G474

// ------------------------------------------------------------------ Cortex-M4 core (PM0214 §4)
inline constexpr std::uint32_t NVIC_ISER0 = 0xE000E100u;
inline constexpr std::uint32_t NVIC_IPR0 = 0xE000E400u;
inline constexpr std::uint32_t SCB_VTOR = 0xE000ED08u;

}  // namespace board::soc
