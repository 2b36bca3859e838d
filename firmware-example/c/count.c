/* Measurement build of the C firmware (scripts/measure-firmware.sh), the C twin of the Rust
   `count` binary: 40 valid control steps of turbine 0 through the C ABI, then the 41st
   framed by two marker functions so an instruction trace can count the instructions of one
   wakesteer_controller_step call, with the stack painted to measure that call's stack use
   (and, the same way, that of wakesteer_blob_validate and wakesteer_controller_init).
   Prints "STACK_VALIDATE <bytes>", "STACK_INIT <bytes>", "STACK <bytes>" and
   "SIZES controller <bytes> storage <bytes>", exits 0. */
#include <stdint.h>

#include "semihosting.h"
#include "trace.h"
#include "wakesteer.h"

__attribute__((noinline, used)) void wakesteer_mark_begin(void) { __asm__ volatile("nop"); }
__attribute__((noinline, used)) void wakesteer_mark_end(void) { __asm__ volatile("nop\n\tnop"); }

#define PAINT 0xDEADBEEFu
#define PAINT_BYTES (16u * 1024u)

static wakesteer_controller_storage controller;

/* Paint [sp - PAINT_BYTES, sp - 64) (the margin keeps this frame's locals out), and find
   the deepest word that changed, as stack bytes used below sp. Macros, not functions, so
   the painting itself runs in main's frame. */
#define PAINT_STACK(sp, lo, hi)                                                 \
  do {                                                                          \
    __asm__ volatile("mov %0, sp" : "=r"(sp));                                  \
    lo = sp - PAINT_BYTES;                                                      \
    hi = sp - 64;                                                               \
    for (uint32_t a_ = lo; a_ < hi; a_ += 4) *(volatile uint32_t *)a_ = PAINT;  \
  } while (0)
#define STACK_USED(sp, lo, hi, used)                                            \
  do {                                                                          \
    uint32_t deepest_ = hi;                                                     \
    for (uint32_t a_ = lo; a_ < hi; a_ += 4) {                                  \
      if (*(volatile uint32_t *)a_ != PAINT) {                                  \
        deepest_ = a_;                                                          \
        break;                                                                  \
      }                                                                         \
    }                                                                           \
    used = sp - deepest_;                                                       \
  } while (0)

static wakesteer_sample sample(uint32_t k) {
  volatile float ws = 10.0f + 0.01f * (float)k, wd = 270.0f, yaw = 0.1f * (float)k;
  wakesteer_sample s = {ws, wd, yaw};
  return s;
}

int main(void) {
  const uint8_t *blob = wakesteer_policy_start;
  size_t blob_len = (size_t)(wakesteer_policy_end - wakesteer_policy_start);
  uint32_t sp, lo, hi, validate_used, init_used, step_used;
  wakesteer_blob_info info;
  PAINT_STACK(sp, lo, hi);
  wakesteer_error v = wakesteer_blob_validate(blob, blob_len, &info);
  STACK_USED(sp, lo, hi, validate_used);
  if (v != WAKESTEER_ERROR_OK) return 2;
  PAINT_STACK(sp, lo, hi);
  wakesteer_error e = wakesteer_controller_init(&controller, sizeof controller, blob, blob_len, 0);
  STACK_USED(sp, lo, hi, init_used);
  if (e != WAKESTEER_ERROR_OK) return 2;
  wakesteer_command c;
  for (uint32_t k = 0; k < 40; k++) {
    wakesteer_sample s = sample(k);
    if (wakesteer_controller_step(&controller, &s, &c) != WAKESTEER_ERROR_OK) return 4;
  }
  wakesteer_sample s = sample(40);
  PAINT_STACK(sp, lo, hi);
  wakesteer_mark_begin();
  e = wakesteer_controller_step(&controller, &s, &c);
  wakesteer_mark_end();
  STACK_USED(sp, lo, hi, step_used);
  if (e != WAKESTEER_ERROR_OK) return 4;
  sh_str("STACK_VALIDATE ");
  sh_dec(validate_used);
  sh_char('\n');
  sh_str("STACK_INIT ");
  sh_dec(init_used);
  sh_char('\n');
  sh_str("STACK ");
  sh_dec(step_used);
  sh_char('\n');
  sh_str("SIZES controller ");
  sh_dec((uint32_t)wakesteer_controller_size());
  sh_str(" storage ");
  sh_dec((uint32_t)sizeof controller);
  sh_char('\n');
  return 0;
}
