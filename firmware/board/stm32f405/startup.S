/* Reset entry of the STM32F405 formation image (docs/board.md, "Boot sequence").
 * The FPU is enabled (CPACR CP10/CP11 full access, then dsb; isb) here, before any
 * compiled code: a hard-float build may use FPU registers (as 64-bit scratch) in any
 * C++ function, and an FPU instruction with CPACR = 0 is a UsageFault (NOCP). */
    .syntax unified
    .thumb
    .section .text.Reset_Handler, "ax", %progbits
    .global Reset_Handler
    .type Reset_Handler, %function
    .thumb_func
Reset_Handler:
    ldr r0, =0xE000ED88        /* SCB->CPACR */
    ldr r1, [r0]
    orr r1, r1, #(0xF << 20)   /* CP10, CP11: full access */
    str r1, [r0]
    dsb
    isb
    ldr r0, =__stack_top       /* the hardware loaded it from vector 0 too */
    mov sp, r0
    bl board_runtime_init      /* VTOR, .data, .bss, stack paint, constructors */
    bl main
    bl board_main_returned     /* r0 = main's status; never returns */
1:  b 1b
    .size Reset_Handler, . - Reset_Handler
    .ltorg
