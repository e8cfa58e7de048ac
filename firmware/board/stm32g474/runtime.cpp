// C runtime of the STM32G474 image: the vector table, .data/.bss set-up, stack paint,
// static constructors and the default handler (docs/board.md). No heap: no _sbrk, no heap
// section. The reset entry is the STM32F405 image's startup.S (FPU on, SP, then
// board_runtime_init and main), shared because it is the same Cortex-M4F sequence.
#include <array>
#include <cstddef>
#include <cstdint>

#include "soc.hpp"

extern "C" {
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
extern std::uint32_t __stack_bottom[];
extern std::uint32_t __stack_top[];
extern const std::uint32_t __isr_vector_start[];
using InitFn = void (*)();
extern const InitFn __preinit_array_start[];
extern const InitFn __preinit_array_end[];
extern const InitFn __init_array_start[];
extern const InitFn __init_array_end[];

void Reset_Handler();
void board_runtime_init();
[[noreturn]] void board_main_returned(int status);
void Default_Handler();
void TIM2_IRQHandler();
void FDCAN1_IT0_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void FDCAN1_IT1_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void board_initial_sp();  // = __stack_top (stm32g474.ld)
}

namespace {
constexpr std::uint32_t kStackPaint = 0xC0FFEE11u;
}  // namespace

extern "C" void board_runtime_init() {
  board::soc::reg(board::soc::SCB_VTOR) = reinterpret_cast<std::uintptr_t>(__isr_vector_start);
  const std::uint32_t* src = __data_load;
  for (std::uint32_t* dst = __data_start; dst < __data_end; ++dst, ++src) *dst = *src;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end; ++dst) *dst = 0;
  std::uint32_t here = 0;  // paint the free stack below this frame, for the high-water mark
  auto* limit = reinterpret_cast<std::uint32_t*>(reinterpret_cast<std::uintptr_t>(&here) - 64u);
  for (std::uint32_t* p = __stack_bottom; p < limit; ++p) *p = kStackPaint;
  for (const InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (const InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();
}

// main returned (a failed start, or the tick source stopped): park; the status is in r0
// for a debugger.
extern "C" [[noreturn]] void board_main_returned(int) {
  for (;;) __asm__ volatile("wfi");
}

extern "C" void Default_Handler() {
  for (;;) __asm__ volatile("wfi");  // IPSR names the vector (attach a debugger)
}

namespace {
using Vector = void (*)();
constexpr std::size_t kVectors = 16 + board::soc::irq_count;
constexpr std::array<Vector, kVectors> make_vectors() {
  std::array<Vector, kVectors> v{};
  v[0] = board_initial_sp;
  v[1] = Reset_Handler;
  for (std::size_t i = 2; i < kVectors; ++i) v[i] = Default_Handler;
  for (std::size_t i : {7u, 8u, 9u, 10u, 13u}) v[i] = nullptr;  // reserved
  v[16 + board::soc::IRQ_FDCAN1_IT0] = FDCAN1_IT0_IRQHandler;
  v[16 + board::soc::IRQ_FDCAN1_IT1] = FDCAN1_IT1_IRQHandler;
  v[16 + board::soc::IRQ_TIM2] = TIM2_IRQHandler;
  return v;
}
}  // namespace

// 16 system exceptions + the STM32G474's 102 interrupts (RM0440 table 97): FDCAN1_IT0/IT1
// at 0x94/0x98, TIM2 at 0xB0, FMAC (the last) at 0x1D4.
extern "C" __attribute__((section(".isr_vector"), used)) const std::array<Vector, kVectors> board_vectors =
    make_vectors();
static_assert(sizeof(board_vectors) == 0x1D8, "vector table: 118 words");
static_assert((16 + board::soc::IRQ_TIM2) * 4 == 0xB0 && (16 + board::soc::IRQ_FDCAN1_IT0) * 4 == 0x94 &&
                  (16 + board::soc::IRQ_FMAC) * 4 == 0x1D4,
              "vector offsets of RM0440 table 97");
