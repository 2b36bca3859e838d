/* Semihosting for the C firmware: console output and exit with a status code, the same
   calls the Rust firmware makes (cortex-m-semihosting): SYS_OPEN ":tt", SYS_WRITE, and
   SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit, so QEMU exits with the code. */
#ifndef WAKESTEER_SEMIHOSTING_H
#define WAKESTEER_SEMIHOSTING_H

#include <stddef.h>
#include <stdint.h>

/* Buffered console output (flushed when full and by sh_flush / sh_exit). */
void sh_write(const char *s, size_t n);
void sh_str(const char *s);
void sh_dec(uint32_t v);
void sh_hex(uint32_t v);
void sh_char(char c);
void sh_flush(void);
/* Flushes the output and stops QEMU with `code`. */
void sh_exit(uint32_t code) __attribute__((noreturn));

#endif
