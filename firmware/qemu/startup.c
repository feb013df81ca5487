/* Reset for QEMU's mps2-an500 (Cortex-M7 with the double-precision FPU): the vector table, the
 * FPU enabled before the first floating-point instruction, then newlib's rdimon start-up
 * (_start: stack and heap limits, .bss, argv and stdio over semihosting), which calls main and
 * ends the emulation with main's exit status. A fault prints nothing and stops (QEMU then runs
 * until its time limit: the checker's timeout reports it). */
#include <stdint.h>

extern void _start(void);
extern uint32_t __stack_top;
void pcc_qemu_reset(void);

#define PCC_CPACR (*(volatile uint32_t *)0xE000ED88u)

void pcc_qemu_reset(void) {
  PCC_CPACR |= 0xFu << 20; /* CP10 and CP11: full access */
  __asm volatile("dsb\n\tisb" ::: "memory");
  _start();
  for (;;) {
  }
}

static void pcc_qemu_fault(void) {
  for (;;) {
  }
}

typedef void (*pcc_vector_t)(void);
__attribute__((section(".vectors"), used)) const pcc_vector_t pcc_qemu_vectors[16] = {
    (pcc_vector_t)(uintptr_t)&__stack_top, pcc_qemu_reset,
    pcc_qemu_fault, pcc_qemu_fault, pcc_qemu_fault, pcc_qemu_fault, pcc_qemu_fault,
    0, 0, 0, 0, pcc_qemu_fault, pcc_qemu_fault, 0, pcc_qemu_fault, pcc_qemu_fault};
