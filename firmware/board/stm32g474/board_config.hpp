// The node configuration of the STM32G474 image: the same vehicle as the STM32F405
// image (vehicle 1 of host_sim/scenarios/default.toml), so the same constexpr data in
// flash, kept in one place (regenerate it there: firmware/board/stm32f405/board_config.hpp
// says how). Both boards run TIM2 at the configured control rate, which that header checks.
#pragma once

#include "../stm32f405/board_config.hpp"
