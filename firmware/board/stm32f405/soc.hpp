// STM32F405/407 register addresses and bits the board image uses (RM0090 rev 19, PM0214
// for the Cortex-M4 core registers). Own definitions, no vendor headers, like
// hal/stm32f4/bxcan_regs.hpp; bxCAN registers stay there.
#pragma once

#include <cstdint>

namespace board::soc {

// ------------------------------------------------------------------ access
[[nodiscard]] inline volatile std::uint32_t& reg(std::uint32_t address) noexcept {
  // Deviation (intentional): integer-to-pointer cast is how MMIO is reached.
  return *reinterpret_cast<volatile std::uint32_t*>(static_cast<std::uintptr_t>(address));
}
[[nodiscard]] inline volatile std::uint8_t& reg8(std::uint32_t address) noexcept {
  return *reinterpret_cast<volatile std::uint8_t*>(static_cast<std::uintptr_t>(address));
}

// ------------------------------------------------------------------ RCC (§7.3), 0x40023800
inline constexpr std::uint32_t RCC = 0x40023800u;
inline constexpr std::uint32_t RCC_CR = RCC + 0x00u;
inline constexpr std::uint32_t RCC_PLLCFGR = RCC + 0x04u;
inline constexpr std::uint32_t RCC_CFGR = RCC + 0x08u;
inline constexpr std::uint32_t RCC_AHB1ENR = RCC + 0x30u;
inline constexpr std::uint32_t RCC_APB1ENR = RCC + 0x40u;
inline constexpr std::uint32_t CR_HSION = 1u << 0, CR_HSIRDY = 1u << 1, CR_HSEON = 1u << 16, CR_HSERDY = 1u << 17,
                               CR_HSEBYP = 1u << 18, CR_PLLON = 1u << 24, CR_PLLRDY = 1u << 25;
inline constexpr std::uint32_t PLLCFGR_PLLSRC_HSE = 1u << 22;
[[nodiscard]] constexpr std::uint32_t pllcfgr(std::uint32_t m, std::uint32_t n, std::uint32_t p,
                                              std::uint32_t q) noexcept {
  return (m & 0x3Fu) | ((n & 0x1FFu) << 6) | (((p / 2u - 1u) & 0x3u) << 16) | PLLCFGR_PLLSRC_HSE |
         ((q & 0xFu) << 24);
}
inline constexpr std::uint32_t CFGR_SW_mask = 0x3u, CFGR_SW_PLL = 0x2u, CFGR_SWS_mask = 0x3u << 2,
                               CFGR_SWS_PLL = 0x2u << 2;
inline constexpr std::uint32_t CFGR_HPRE_div1 = 0x0u << 4;
inline constexpr std::uint32_t CFGR_PPRE1_div4 = 0x5u << 10;
inline constexpr std::uint32_t CFGR_PPRE2_div2 = 0x4u << 13;
inline constexpr std::uint32_t AHB1ENR_GPIOBEN = 1u << 1;
inline constexpr std::uint32_t APB1ENR_TIM2EN = 1u << 0, APB1ENR_CAN1EN = 1u << 25, APB1ENR_PWREN = 1u << 28;

// ------------------------------------------------------------------ PWR (§5.4), FLASH (§3.9)
inline constexpr std::uint32_t PWR_CR = 0x40007000u;
inline constexpr std::uint32_t PWR_CR_VOS = 1u << 14;  // scale 1: needed for 168 MHz
inline constexpr std::uint32_t FLASH_ACR = 0x40023C00u;
inline constexpr std::uint32_t ACR_LATENCY_5WS = 5u, ACR_LATENCY_mask = 0x7u, ACR_PRFTEN = 1u << 8,
                               ACR_ICEN = 1u << 9, ACR_DCEN = 1u << 10;

// ------------------------------------------------------------------ GPIOB (§8.4), 0x40020400
inline constexpr std::uint32_t GPIOB = 0x40020400u;
inline constexpr std::uint32_t GPIO_MODER = 0x00u, GPIO_OSPEEDR = 0x08u, GPIO_PUPDR = 0x0Cu, GPIO_AFRH = 0x24u;
inline constexpr std::uint32_t GPIO_MODE_AF = 0x2u, GPIO_SPEED_HIGH = 0x2u, GPIO_PULL_UP = 0x1u;
inline constexpr std::uint32_t AF9_CAN1 = 9u;

// ------------------------------------------------------------------ TIM2 (§18.4), 0x40000000, 32-bit
inline constexpr std::uint32_t TIM2 = 0x40000000u;
inline constexpr std::uint32_t TIM_CR1 = 0x00u, TIM_DIER = 0x0Cu, TIM_SR = 0x10u, TIM_EGR = 0x14u, TIM_CNT = 0x24u,
                               TIM_PSC = 0x28u, TIM_ARR = 0x2Cu;
inline constexpr std::uint32_t CR1_CEN = 1u << 0, CR1_URS = 1u << 2, DIER_UIE = 1u << 0, SR_UIF = 1u << 0,
                               EGR_UG = 1u << 0;

// ------------------------------------------------------------------ interrupt numbers (RM0090 table 61)
inline constexpr std::uint32_t IRQ_CAN1_TX = 19, IRQ_CAN1_RX0 = 20, IRQ_CAN1_RX1 = 21, IRQ_CAN1_SCE = 22,
                               IRQ_TIM2 = 28, IRQ_FPU = 81;
inline constexpr std::uint32_t irq_count = 82;  // 0..81 on the STM32F405/407

// ------------------------------------------------------------------ Cortex-M4 core (PM0214 §4)
inline constexpr std::uint32_t NVIC_ISER0 = 0xE000E100u;
inline constexpr std::uint32_t NVIC_IPR0 = 0xE000E400u;  // one byte per IRQ, 4 priority bits (7:4)
inline constexpr std::uint32_t SCB_VTOR = 0xE000ED08u;
inline constexpr std::uint32_t SCB_CPACR = 0xE000ED88u;

}  // namespace board::soc
