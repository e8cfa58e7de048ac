// C runtime of the STM32F405 image: the vector table, .data/.bss set-up, static
// constructors, the default handler and (FORMATION_BOARD_SEMIHOSTING builds, for QEMU
// only) a semihosting console and exit. No heap: there is no _sbrk and no heap section,
// so anything that needs malloc fails to link (docs/board.md).
#include "runtime.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

#include "soc.hpp"

extern "C" {
// From the linker script (stm32f405.ld).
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
// Handlers the image uses or names; every other slot is Default_Handler.
void TIM2_IRQHandler();
void CAN1_TX_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void CAN1_RX0_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void CAN1_RX1_IRQHandler() __attribute__((weak, alias("Default_Handler")));
void CAN1_SCE_IRQHandler() __attribute__((weak, alias("Default_Handler")));
}

namespace {
constexpr std::uint32_t kStackPaint = 0xC0FFEE11u;
}  // namespace

namespace board {

std::uint32_t stack_used_bytes() noexcept {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_size_bytes() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

#if defined(FORMATION_BOARD_SEMIHOSTING)
namespace {
std::uint32_t semihost(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
char g_line[96];
std::size_t g_len = 0;
void put(char c) noexcept {
  g_line[g_len++] = c;
  if (c == '\n' || g_len == sizeof(g_line) - 1) {
    g_line[g_len] = '\0';
    static_cast<void>(semihost(0x04u, g_line));  // SYS_WRITE0
    g_len = 0;
  }
}
}  // namespace

void write(const char* s) noexcept {
  while (*s != '\0') put(*s++);
}
void write_u(std::uint32_t v) noexcept {
  char digits[10];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  while (n > 0) put(digits[--n]);
}
void write_i(std::int32_t v) noexcept {
  if (v < 0) {
    put('-');
    write_u(0u - static_cast<std::uint32_t>(v));
  } else {
    write_u(static_cast<std::uint32_t>(v));
  }
}
[[noreturn]] void exit(int status) noexcept {
  if (g_len != 0) put('\n');
  // SYS_EXIT_EXTENDED {ADP_Stopped_ApplicationExit, status}: QEMU exits with `status`.
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(status)};
  static_cast<void>(semihost(0x20u, block));
  for (;;) {
  }
}
#else
void write(const char*) noexcept {}
void write_u(std::uint32_t) noexcept {}
void write_i(std::int32_t) noexcept {}
[[noreturn]] void exit(int) noexcept {
  for (;;) __asm__ volatile("wfi");
}
#endif

}  // namespace board

extern "C" void board_runtime_init() {
  board::soc::reg(board::soc::SCB_VTOR) = reinterpret_cast<std::uintptr_t>(__isr_vector_start);
  const std::uint32_t* src = __data_load;
  for (std::uint32_t* dst = __data_start; dst < __data_end; ++dst, ++src) *dst = *src;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end; ++dst) *dst = 0;
  // Paint the stack below this frame (with a margin) for the high-water mark.
  std::uint32_t here = 0;
  auto* limit = reinterpret_cast<std::uint32_t*>(reinterpret_cast<std::uintptr_t>(&here) - 64u);
  for (std::uint32_t* p = __stack_bottom; p < limit; ++p) *p = kStackPaint;
  for (const InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (const InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();
}

extern "C" [[noreturn]] void board_main_returned(int status) {
  board::write("formation-target: main returned ");  // the target runner's convention
  board::write_i(status);
  board::write("\n");
  board::exit(status);
}

// Every unexpected exception or interrupt: report (QEMU build) and stop. On the real
// board it parks the core in WFI (attach a debugger: IPSR names the vector).
namespace {
[[noreturn]] void board_fault(std::uint32_t ipsr) noexcept {
  board::write("formation-board: FAULT, exception ");
  board::write_u(ipsr & 0x1FFu);
  board::write("\n");
  board::exit(4);
}
}  // namespace
extern "C" void Default_Handler() {
  std::uint32_t ipsr = 0;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  board_fault(ipsr);
}

// ------------------------------------------------------------------ vector table
namespace {
using Vector = void (*)();
constexpr std::size_t kVectors = 16 + board::soc::irq_count;
}  // namespace
// The initial stack pointer (= __stack_top, defined by stm32f405.ld), declared as a
// function so the table needs no cast.
extern "C" void board_initial_sp();

namespace {
constexpr std::array<Vector, kVectors> make_vectors() {
  std::array<Vector, kVectors> v{};
  v[0] = board_initial_sp;
  v[1] = Reset_Handler;
  for (std::size_t i = 2; i < kVectors; ++i) v[i] = Default_Handler;  // NMI .. FPU
  for (std::size_t i : {7u, 8u, 9u, 10u, 13u}) v[i] = nullptr;         // reserved
  v[16 + board::soc::IRQ_CAN1_TX] = CAN1_TX_IRQHandler;
  v[16 + board::soc::IRQ_CAN1_RX0] = CAN1_RX0_IRQHandler;
  v[16 + board::soc::IRQ_CAN1_RX1] = CAN1_RX1_IRQHandler;
  v[16 + board::soc::IRQ_CAN1_SCE] = CAN1_SCE_IRQHandler;
  v[16 + board::soc::IRQ_TIM2] = TIM2_IRQHandler;
  return v;
}
}  // namespace

// 16 system exceptions + the STM32F405's 82 interrupts (RM0090 table 61): TIM2 at
// offset 0xB0, CAN1 TX/RX0/RX1/SCE at 0x8C/0x90/0x94/0x98, FPU (the last) at 0x184.
extern "C" __attribute__((section(".isr_vector"), used)) const std::array<Vector, kVectors> board_vectors =
    make_vectors();
static_assert(sizeof(board_vectors) == 0x188, "vector table: 98 words");
static_assert((16 + board::soc::IRQ_TIM2) * 4 == 0xB0 && (16 + board::soc::IRQ_CAN1_TX) * 4 == 0x8C &&
                  (16 + board::soc::IRQ_CAN1_SCE) * 4 == 0x98,
              "vector offsets of RM0090 table 61");
