/* Start-up of the C firmware: vector table, reset handler (copy .data, zero .bss, enable
   the FPU, since the Rust library is built for the hard-float ABI), and fault handlers
   that report over semihosting and exit with code 9. */
#include <stdint.h>

#include "semihosting.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _stack_top;
int main(void);

void reset_handler(void) __attribute__((noreturn));
static void fault_handler(void) __attribute__((noreturn));

static void fault_handler(void) {
  sh_str("ERROR fault\n");
  sh_exit(9);
}

/* Initial stack pointer, then the 15 system exceptions; no interrupts are used. */
__attribute__((section(".vector_table"), used)) static const void *const vector_table[16] = {
    &_stack_top,   reset_handler, fault_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, 0,             0,             0,             0,             fault_handler,
    fault_handler, 0,             fault_handler, fault_handler,
};

void reset_handler(void) {
  uint32_t *src = &_sidata;
  for (uint32_t *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t *dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  /* CPACR: full access to coprocessors 10 and 11 (the FPU). */
  volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  sh_exit((uint32_t)main());
}
