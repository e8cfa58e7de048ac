// Runtime services of the STM32F405 image (runtime.cpp). The console functions write
// through semihosting in the QEMU build (FORMATION_BOARD_SEMIHOSTING) and do nothing on
// the real board, where a semihosting BKPT without a debugger would fault.
#pragma once

#include <cstdint>

namespace board {

void write(const char* s) noexcept;
void write_u(std::uint32_t v) noexcept;
void write_i(std::int32_t v) noexcept;
/// QEMU build: semihosting exit with `status`. Real board: WFI forever.
[[noreturn]] void exit(int status) noexcept;

/// Stack high-water mark (the stack is painted at start-up) and the reserved size.
[[nodiscard]] std::uint32_t stack_used_bytes() noexcept;
[[nodiscard]] std::uint32_t stack_size_bytes() noexcept;

}  // namespace board
