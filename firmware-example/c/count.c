/* Measurement build of the C firmware (scripts/measure-firmware.sh), the C twin of the Rust
   `count` binary: 40 valid control steps of turbine 0 through the C ABI, then the 41st
   framed by two marker functions so an instruction trace can count the instructions of one
   wakesteer_controller_step call, with the stack painted to measure that call's stack use.
   Prints "STACK <bytes>" and "SIZES controller <bytes>", exits 0. */
#include <stdint.h>

#include "semihosting.h"
#include "trace.h"
#include "wakesteer.h"

__attribute__((noinline, used)) void wakesteer_mark_begin(void) { __asm__ volatile("nop"); }
__attribute__((noinline, used)) void wakesteer_mark_end(void) { __asm__ volatile("nop\n\tnop"); }

#define PAINT 0xDEADBEEFu
#define PAINT_BYTES (16u * 1024u)

static wakesteer_controller_storage controller;

static wakesteer_sample sample(uint32_t k) {
  volatile float ws = 10.0f + 0.01f * (float)k, wd = 270.0f, yaw = 0.1f * (float)k;
  wakesteer_sample s = {ws, wd, yaw};
  return s;
}

int main(void) {
  const uint8_t *blob = wakesteer_policy_start;
  size_t blob_len = (size_t)(wakesteer_policy_end - wakesteer_policy_start);
  if (wakesteer_controller_init(&controller, sizeof controller, blob, blob_len, 0) != WAKESTEER_ERROR_OK) return 2;
  wakesteer_command c;
  for (uint32_t k = 0; k < 40; k++) {
    wakesteer_sample s = sample(k);
    if (wakesteer_controller_step(&controller, &s, &c) != WAKESTEER_ERROR_OK) return 4;
  }
  /* Paint the stack below the current stack pointer, run one step, find the deepest word
     that changed; the margin keeps this frame's own locals out of the painted region. */
  uint32_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  uint32_t lo = sp - PAINT_BYTES, hi = sp - 64;
  for (uint32_t a = lo; a < hi; a += 4) *(volatile uint32_t *)a = PAINT;
  wakesteer_sample s = sample(40);
  wakesteer_mark_begin();
  wakesteer_error e = wakesteer_controller_step(&controller, &s, &c);
  wakesteer_mark_end();
  uint32_t deepest = hi;
  for (uint32_t a = lo; a < hi; a += 4) {
    if (*(volatile uint32_t *)a != PAINT) {
      deepest = a;
      break;
    }
  }
  if (e != WAKESTEER_ERROR_OK) return 4;
  sh_str("STACK ");
  sh_dec(sp - deepest);
  sh_char('\n');
  sh_str("SIZES controller ");
  sh_dec((uint32_t)wakesteer_controller_size());
  sh_str(" storage ");
  sh_dec((uint32_t)sizeof controller);
  sh_char('\n');
  return 0;
}
