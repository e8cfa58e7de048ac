// What main.cpp needs from a board: its core clock and its CAN port. One .cpp per board
// implements it (stm32f405.cpp: bxCAN on CAN1; generic_m0plus.cpp: no CAN controller).
#pragma once

#include <cstdint>

#include "hal/can_port.hpp"

namespace board {

/// The core clock SysTick counts (Hz, a multiple of 1 MHz).
[[nodiscard]] std::uint32_t core_hz() noexcept;
/// The CAN port object (static; not started). Safe to call from static constructors.
[[nodiscard]] hal::CanPort& can_port() noexcept;
/// Pins, clocks and controller start; the port's status (a failure leaves it not_ready).
[[nodiscard]] hal::CanStatus can_start() noexcept;

}  // namespace board
