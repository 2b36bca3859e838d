/* Semihosting calls (bkpt 0xAB) and a small output buffer: semihosting traps are slow, so
   text is written in 4 KiB batches, like the Rust firmware's. */
#include "semihosting.h"

#define SYS_OPEN 0x01
#define SYS_WRITE 0x05
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026

static uint32_t semihost(uint32_t op, const void *arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void *r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

static char buf[4096];
static size_t len;
static int32_t out_fd = -1;

void sh_flush(void) {
  if (out_fd < 0) {
    const uint32_t open_args[3] = {(uint32_t)(uintptr_t)":tt", 4 /* "w" */, 3};
    out_fd = (int32_t)semihost(SYS_OPEN, open_args);
  }
  if (len > 0 && out_fd >= 0) {
    const uint32_t write_args[3] = {(uint32_t)out_fd, (uint32_t)(uintptr_t)buf, (uint32_t)len};
    semihost(SYS_WRITE, write_args);
  }
  len = 0;
}

void sh_char(char c) {
  if (len == sizeof buf) sh_flush();
  buf[len++] = c;
}

void sh_write(const char *s, size_t n) {
  for (size_t i = 0; i < n; i++) sh_char(s[i]);
}

void sh_str(const char *s) {
  while (*s) sh_char(*s++);
}

void sh_dec(uint32_t v) {
  char d[10];
  int n = 0;
  do {
    d[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v);
  while (n) sh_char(d[--n]);
}

void sh_hex(uint32_t v) {
  for (int i = 7; i >= 0; i--) {
    uint32_t nib = (v >> (4 * i)) & 0xf;
    sh_char((char)(nib < 10 ? '0' + nib : 'a' + nib - 10));
  }
}

void sh_exit(uint32_t code) {
  sh_flush();
  const uint32_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, code};
  semihost(SYS_EXIT_EXTENDED, block);
  for (;;) __asm__ volatile("bkpt 0");
}
