/* The embedded blob and SCADA trace (blobs.S) and the trace reader: "WSTR", u32 turbines,
   u32 samples, then per sample wind speed, direction and one yaw offset per turbine, f32 LE
   (export::trace). */
#ifndef WAKESTEER_FW_TRACE_H
#define WAKESTEER_FW_TRACE_H

#include <stdint.h>
#include <string.h>

#include "wakesteer.h"

extern const uint8_t wakesteer_policy_start[], wakesteer_policy_end[];
extern const uint8_t wakesteer_trace_start[], wakesteer_trace_end[];

typedef struct {
  uint32_t n_turbines, n_samples;
  const uint8_t *data;
} fw_trace;

static inline uint32_t fw_le32(const uint8_t *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* 0 on success, -1 if the embedded trace is malformed. */
static inline int fw_trace_parse(fw_trace *t) {
  const uint8_t *b = wakesteer_trace_start;
  uint32_t len = (uint32_t)(wakesteer_trace_end - wakesteer_trace_start);
  if (len < 12 || memcmp(b, "WSTR", 4) != 0) return -1;
  t->n_turbines = fw_le32(b + 4);
  t->n_samples = fw_le32(b + 8);
  t->data = b + 12;
  if (t->n_turbines == 0 || (uint64_t)t->n_samples * (2 + t->n_turbines) * 4 != len - 12) return -1;
  return 0;
}

static inline float fw_f32(const uint8_t *p) {
  uint32_t u = fw_le32(p);
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

static inline wakesteer_sample fw_trace_sample(const fw_trace *t, uint32_t k, uint32_t turbine) {
  const uint8_t *row = t->data + (uint32_t)(k * (2 + t->n_turbines) * 4);
  wakesteer_sample s = {fw_f32(row), fw_f32(row + 4), fw_f32(row + 8 + 4 * turbine)};
  return s;
}

static inline uint32_t fw_bits(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

#endif
