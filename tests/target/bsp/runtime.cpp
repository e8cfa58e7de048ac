// Startup, semihosting console/exit, fault and heap traps, instruction counter and
// stack high-water mark for the emulated test machines. See target.hpp.
#include "target.hpp"

#include <cstddef>
#include <cstdint>

#if !defined(FORMATION_QEMU_CPU_HZ) || !defined(FORMATION_QEMU_ICOUNT_SHIFT)
#error "the build must define FORMATION_QEMU_CPU_HZ and FORMATION_QEMU_ICOUNT_SHIFT"
#endif

// Symbols from the linker script (sections.ld) and startup.S.
extern "C" {
extern std::uint32_t __data_start[];
extern std::uint32_t __data_end[];
extern const std::uint32_t __data_load[];
extern std::uint32_t __bss_start[];
extern std::uint32_t __bss_end[];
extern std::uint32_t __stack_top[];
using InitFn = void (*)();
extern const InitFn __preinit_array_start[];
extern const InitFn __preinit_array_end[];
extern const InitFn __init_array_start[];
extern const InitFn __init_array_end[];

void Reset_Handler();
void formation_fault_entry();
std::uint32_t formation_instr_ticks(std::uint32_t start);
std::uint32_t formation_ticks_to_instructions(std::uint32_t ticks);
std::uint32_t formation_instr_loop(std::uint32_t iterations);
std::uint32_t formation_instr_nops();

void formation_target_init();
[[noreturn]] void formation_target_main_returned(int status);
[[noreturn]] void formation_fault(const std::uint32_t* frame, std::uint32_t ipsr);
void* _sbrk(std::ptrdiff_t increment);
}

namespace {

constexpr std::uint32_t kStackPaint = 0xC0FFEE11U;

// ------------------------------------------------------------------ registers
// The only MMIO in the BSP: SysTick (ARMv6-M/ARMv7-M system control space).
struct SysTickRegs {
  std::uint32_t ctrl;
  std::uint32_t load;
  std::uint32_t val;
  std::uint32_t calib;
};
// NOLINTNEXTLINE(performance-no-int-to-ptr): fixed architectural address
SysTickRegs* systick() noexcept { return reinterpret_cast<SysTickRegs*>(0xE000E010U); }

// ------------------------------------------------------------------ semihosting

constexpr std::uint32_t kSysWrite0 = 0x04U;
constexpr std::uint32_t kSysExit = 0x18U;
constexpr std::uint32_t kSysExitExtended = 0x20U;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026U;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023U;

std::uint32_t semihost(std::uint32_t op, const void* arg) noexcept {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

// ------------------------------------------------------------------ console

char g_line[120];
std::size_t g_len = 0;

void put(char c) noexcept {
  g_line[g_len++] = c;
  if (c == '\n' || g_len == sizeof(g_line) - 1) target::flush();
}

std::uint32_t g_failures = 0;

}  // namespace

namespace target {

void flush() noexcept {
  if (g_len == 0) return;
  g_line[g_len] = '\0';
  static_cast<void>(semihost(kSysWrite0, g_line));
  g_len = 0;
}

void write(const char* s) noexcept {
  while (*s != '\0') put(*s++);
}

void write_u(std::uint32_t v) noexcept {
  char digits[10];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10U);
    v /= 10U;
  } while (v != 0U);
  while (n > 0) put(digits[--n]);
}

void write(std::int32_t v) noexcept {
  if (v < 0) {
    put('-');
    write_u(0U - static_cast<std::uint32_t>(v));
  } else {
    write_u(static_cast<std::uint32_t>(v));
  }
}

void write_hex(std::uint32_t v) noexcept {
  put('0');
  put('x');
  for (int shift = 28; shift >= 0; shift -= 4) {
    put("0123456789abcdef"[(v >> shift) & 0xFU]);
  }
}

void write_i64(std::int64_t v) noexcept {
  const auto u = static_cast<std::uint64_t>(v);
  write_hex(static_cast<std::uint32_t>(u >> 32));
  for (int shift = 28; shift >= 0; shift -= 4) {
    put("0123456789abcdef"[(static_cast<std::uint32_t>(u) >> shift) & 0xFU]);
  }
}

[[noreturn]] void exit(int status) noexcept {
  flush();
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  static_cast<void>(semihost(kSysExitExtended, block));
  // An emulator without SYS_EXIT_EXTENDED returns here: the 32-bit SYS_EXIT carries
  // only the reason, which QEMU maps to exit status 0 (application exit) or 1.
  static_cast<void>(semihost(kSysExit, reinterpret_cast<const void*>(
                                           status == 0 ? kAdpStoppedApplicationExit
                                                       : kAdpStoppedRunTimeErrorUnknown)));
  for (;;) {
  }
}

// ------------------------------------------------------------------ instruction counter

namespace {
// Ticks per instruction = clock * 2^shift / 1e9, as a reduced fraction.
constexpr std::uint64_t gcd(std::uint64_t a, std::uint64_t b) { return b == 0 ? a : gcd(b, a % b); }
constexpr std::uint64_t kNumRaw = std::uint64_t{FORMATION_QEMU_CPU_HZ} << FORMATION_QEMU_ICOUNT_SHIFT;
constexpr std::uint64_t kDenRaw = 1000000000ULL;
constexpr std::uint64_t kG = gcd(kNumRaw, kDenRaw);
constexpr auto kTicksNum = static_cast<std::uint32_t>(kNumRaw / kG);
constexpr auto kTicksDen = static_cast<std::uint32_t>(kDenRaw / kG);
// Exact decoding needs >= 2 ticks per instruction (see target.hpp).
static_assert(kTicksNum >= 2 * kTicksDen, "icount shift too small for exact counts at this clock");
// ticks * den must fit 32 bits for ticks < 2^24.
static_assert(kTicksDen < 256, "tick ratio denominator too large for 32-bit decoding");
// kReadOverhead (target.hpp) is verified by the calibration image on both machines.
}  // namespace

void instr_init() noexcept {
  SysTickRegs* st = systick();
  st->ctrl = 0;
  st->load = 0x00FFFFFFU;
  st->val = 0;               // any write clears the counter
  st->ctrl = (1U << 2) | 1U; // CLKSOURCE = processor clock, ENABLE, no TICKINT
}

TickRatio instr_ratio() noexcept { return TickRatio{kTicksNum, kTicksDen}; }

std::uint32_t ticks_to_instructions(std::uint32_t ticks) noexcept {
  const std::uint32_t total = (ticks * kTicksDen + kTicksNum / 2U) / kTicksNum;
  return total > kReadOverhead ? total - kReadOverhead : 0U;
}

std::uint32_t ticks_raw_loop(std::uint32_t iterations) noexcept {
  return formation_instr_loop(iterations == 0 ? 1U : iterations);
}
std::uint32_t ticks_raw_nops() noexcept { return formation_instr_nops(); }

}  // namespace target

extern "C" std::uint32_t formation_ticks_to_instructions(std::uint32_t ticks) {
  return target::ticks_to_instructions(ticks);
}

namespace target {

// ------------------------------------------------------------------ stack

std::uint32_t stack_used_bytes() noexcept {
  const std::uint32_t* p = __bss_end;
  while (p < __stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_room_bytes() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__bss_end));
}

// ------------------------------------------------------------------ checks

void fail(const char* what, const char* file, int line) noexcept {
  ++g_failures;
  write("CHECK FAILED: ");
  write(what);
  write(" at ");
  write(file);
  write(":");
  write(static_cast<std::int32_t>(line));
  write("\n");
}

std::uint32_t failures() noexcept { return g_failures; }

}  // namespace target

// ------------------------------------------------------------------ startup

extern "C" void formation_target_init() {
  const std::uint32_t* src = __data_load;
  for (std::uint32_t* dst = __data_start; dst < __data_end; ++dst, ++src) *dst = *src;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end; ++dst) *dst = 0;
  // Paint the free stack below this frame (with a margin) for the high-water mark.
  std::uint32_t here = 0;
  auto* limit = reinterpret_cast<std::uint32_t*>(reinterpret_cast<std::uintptr_t>(&here) - 64U);
  for (std::uint32_t* p = __bss_end; p < limit; ++p) *p = kStackPaint;
  target::instr_init();
  for (const InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (const InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();
}

extern "C" [[noreturn]] void formation_target_main_returned(int status) {
  target::write("formation-target: stack used ");
  target::write_u(target::stack_used_bytes());
  target::write(" of ");
  target::write_u(target::stack_room_bytes());
  target::write(" bytes\nformation-target: main returned ");
  target::write(static_cast<std::int32_t>(status));
  target::write("\n");
  target::exit(status);
}

extern "C" [[noreturn]] void formation_fault(const std::uint32_t* frame, std::uint32_t ipsr) {
  target::write("\nformation-target: FAULT exception ");
  target::write_u(ipsr & 0x1FFU);
  target::write(" pc ");
  target::write_hex(frame[6]);
  target::write(" lr ");
  target::write_hex(frame[5]);
  target::write("\n");
  target::exit(4);
}

// The image has no heap: anything reaching the allocator ends the test.
extern "C" void* _sbrk(std::ptrdiff_t /*increment*/) {
  target::write("\nformation-target: heap use forbidden (_sbrk called)\n");
  target::exit(3);
}

// ------------------------------------------------------------------ vector table

namespace {
using Vector = void (*)();
}  // namespace
// The initial stack pointer, declared as a function so the table needs no cast.
extern "C" void formation_initial_sp() __asm__("__stack_top");

// 16 system vectors; no interrupt is enabled, so none of the device's IRQs can fire.
__attribute__((section(".isr_vector"), used)) const Vector formation_vectors[16] = {
    formation_initial_sp,  // initial MSP
    Reset_Handler,
    formation_fault_entry,  // NMI
    formation_fault_entry,  // HardFault
    formation_fault_entry,  // MemManage (ARMv7-M)
    formation_fault_entry,  // BusFault (ARMv7-M)
    formation_fault_entry,  // UsageFault (ARMv7-M)
    nullptr, nullptr, nullptr, nullptr,
    formation_fault_entry,  // SVCall
    formation_fault_entry,  // DebugMonitor
    nullptr,
    formation_fault_entry,  // PendSV
    formation_fault_entry,  // SysTick (its interrupt is never enabled)
};
