// Minimal Cortex-M start-up for the example: a 16-entry vector table (no peripheral
// interrupts are used), the reset handler (FPU on for hard-float builds before any
// compiled code runs, then .data copy, .bss zero, static constructors, main; when main
// returns the core parks in WFI) and a default handler that parks the core. The
// symbols come from the board's linker script.
#include <cstdint>

extern "C" {
extern std::uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
void Reset_Handler();
void example_init();
void Default_Handler();
void SysTick_Handler();
}

// The reset entry in assembly: C++ may not call main itself.
extern "C" __attribute__((naked, noreturn)) void Reset_Handler() {
#if defined(__ARM_FP)
  // CPACR (0xE000ED88): CP10/CP11 full access, before GCC may use an FPU register.
  __asm__ volatile(
      "ldr r0, =0xE000ED88\n\tldr r1, [r0]\n\tldr r2, =0x00F00000\n\torr r1, r1, r2\n\tstr r1, [r0]\n\t"
      "dsb\n\tisb\n\t"
      "bl example_init\n\tbl main\n1:\twfi\n\tb 1b");
#else
  __asm__ volatile("bl example_init\n\tbl main\n1:\twfi\n\tb 1b");
#endif
}

// .data from flash, .bss zeroed, static constructors.
extern "C" void example_init() {
  for (std::uint32_t *s = _sidata, *d = _sdata; d < _edata;) *d++ = *s++;
  for (std::uint32_t* d = _sbss; d < _ebss;) *d++ = 0u;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
}

extern "C" void Default_Handler() {
  for (;;) __asm__ volatile("wfi");
}

using Vector = void (*)();
// Initial SP, Reset, NMI, HardFault, 7 reserved / M4 fault entries, SVCall, 2 reserved, PendSV, SysTick.
extern "C" __attribute__((section(".isr_vector"), used)) const Vector example_vectors[16] = {
    reinterpret_cast<Vector>(_estack), Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, nullptr, nullptr, nullptr, nullptr,
    Default_Handler, Default_Handler, nullptr, Default_Handler, SysTick_Handler};
