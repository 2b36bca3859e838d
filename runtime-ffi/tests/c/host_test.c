/*
 * Host test program for the wakesteer C ABI (compiled by the system cc against
 * libwakesteer.a and wakesteer.h; driven by tests/tests/c_abi.rs, which compares what it
 * prints with the Rust runtime).
 *
 *   host_test trace BLOB TRACE     replay a SCADA trace (WSTR file) through one controller
 *                                  per trace column; prints the firmware's line format
 *                                  "C <step> <turbine> <yaw bits hex> <status> <action bits hex>"
 *   host_test blobs BUNDLE TRACE   validate every blob of a bundle (WSBN file: "WSBN", u32
 *                                  count, then per blob u32 length and the bytes, padded to
 *                                  4); for each one that makes controllers, replay the trace
 *                                  and count commands outside the blob's limits
 *   host_test hostile BLOB         API misuse: null pointers, misaligned and short storage,
 *                                  uninitialised and released controllers, misaligned blob,
 *                                  absurd lengths and turbines, non-finite samples
 *
 * Exit status 0 when the run completed (and, for hostile, every check passed).
 */
#include "wakesteer.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned char *read_file(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", path);
    exit(2);
  }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  /* malloc's alignment (at least 8 on every host here) satisfies the blob's 4 bytes. */
  unsigned char *buf = malloc(n > 0 ? (size_t)n : 1);
  if (!buf || (n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n)) {
    fprintf(stderr, "cannot read %s\n", path);
    exit(2);
  }
  fclose(f);
  *len = (size_t)n;
  return buf;
}

static uint32_t le32(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static uint32_t bits(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

static float from_bits(uint32_t u) {
  float x;
  memcpy(&x, &u, sizeof x);
  return x;
}

/* A SCADA trace: n_turbines yaw columns after wind speed and direction. */
typedef struct {
  uint32_t n_turbines, n_samples;
  const unsigned char *data;
} trace_t;

static trace_t parse_trace(const unsigned char *b, size_t len) {
  trace_t t = {0, 0, NULL};
  if (len < 12 || memcmp(b, "WSTR", 4) != 0) {
    fprintf(stderr, "not a trace\n");
    exit(2);
  }
  t.n_turbines = le32(b + 4);
  t.n_samples = le32(b + 8);
  if ((size_t)t.n_samples * (2 + t.n_turbines) * 4 != len - 12) {
    fprintf(stderr, "trace length mismatch\n");
    exit(2);
  }
  t.data = b + 12;
  return t;
}

static wakesteer_sample trace_sample(const trace_t *t, uint32_t k, uint32_t turbine) {
  const unsigned char *row = t->data + (size_t)k * (2 + t->n_turbines) * 4;
  wakesteer_sample s;
  s.wind_speed_ms = from_bits(le32(row));
  s.wind_direction_deg = from_bits(le32(row + 4));
  s.yaw_offset_deg = from_bits(le32(row + 8 + 4 * turbine));
  return s;
}

static int run_trace(const char *blob_path, const char *trace_path) {
  size_t blob_len, trace_len;
  unsigned char *blob = read_file(blob_path, &blob_len);
  unsigned char *tb = read_file(trace_path, &trace_len);
  trace_t tr = parse_trace(tb, trace_len);
  wakesteer_controller_storage *ctrl = calloc(tr.n_turbines, sizeof *ctrl);
  if (!ctrl) return 2;
  for (uint32_t t = 0; t < tr.n_turbines; t++) {
    wakesteer_error e = wakesteer_controller_init(&ctrl[t], sizeof ctrl[t], blob, blob_len, t);
    if (e != WAKESTEER_ERROR_OK) {
      printf("ERROR init turbine %u: %s\n", (unsigned)t, wakesteer_error_name(e));
      return 5;
    }
  }
  printf("BEGIN %u %u\n", (unsigned)tr.n_samples, (unsigned)tr.n_turbines);
  for (uint32_t k = 0; k < tr.n_samples; k++) {
    for (uint32_t t = 0; t < tr.n_turbines; t++) {
      wakesteer_sample s = trace_sample(&tr, k, t);
      wakesteer_command c, again;
      wakesteer_error e = wakesteer_controller_step(&ctrl[t], &s, &c);
      if (e != WAKESTEER_ERROR_OK) {
        printf("ERROR step %u turbine %u: %s\n", (unsigned)k, (unsigned)t, wakesteer_error_name(e));
        return 6;
      }
      /* The stored last command is the one just returned. */
      if (wakesteer_controller_command(&ctrl[t], &again) != WAKESTEER_ERROR_OK ||
          memcmp(&again, &c, sizeof c) != 0) {
        printf("ERROR last command differs at step %u\n", (unsigned)k);
        return 7;
      }
      printf("C %u %u %08x %d %08x\n", (unsigned)k, (unsigned)t, (unsigned)bits(c.yaw_offset_deg),
             (int)c.status, (unsigned)bits(c.action));
    }
  }
  printf("END\n");
  free(ctrl);
  free(tb);
  free(blob);
  return 0;
}

/* Commands outside the blob's limits over the whole trace, for one controller. */
static unsigned limit_violations(void *ctrl, const wakesteer_blob_info *info, const trace_t *tr,
                                 uint32_t turbine) {
  unsigned bad = 0;
  wakesteer_command c;
  if (wakesteer_controller_command(ctrl, &c) != WAKESTEER_ERROR_OK) return 1000000;
  float prev = c.yaw_offset_deg;
  float max_step = info->yaw_rate_deg_s * info->control_interval_s;
  uint32_t col = turbine < tr->n_turbines ? turbine : 0;
  for (uint32_t k = 0; k < tr->n_samples; k++) {
    wakesteer_sample s = trace_sample(tr, k, col);
    if (wakesteer_controller_step(ctrl, &s, &c) != WAKESTEER_ERROR_OK) {
      bad++;
      continue;
    }
    float y = c.yaw_offset_deg;
    /* One f32 rounding of prev + delta may exceed the step by half an ulp. */
    if (!isfinite(y) || y < info->yaw_min_deg || y > info->yaw_max_deg ||
        fabsf(y - prev) > max_step * (1.0f + 1e-6f) + 1e-5f || c.status < 0 || c.status > 3 ||
        !isfinite(c.action) || fabsf(c.action) > 1.0f)
      bad++;
    prev = y;
  }
  return bad;
}

static int run_blobs(const char *bundle_path, const char *trace_path) {
  size_t len, trace_len;
  unsigned char *b = read_file(bundle_path, &len);
  unsigned char *tb = read_file(trace_path, &trace_len);
  trace_t tr = parse_trace(tb, trace_len);
  if (len < 8 || memcmp(b, "WSBN", 4) != 0) {
    fprintf(stderr, "not a bundle\n");
    return 2;
  }
  uint32_t count = le32(b + 4);
  size_t at = 8;
  static wakesteer_controller_storage ctrl;
  for (uint32_t i = 0; i < count; i++) {
    if (at + 4 > len) return 2;
    uint32_t n = le32(b + at);
    at += 4;
    if (at + n > len) return 2;
    /* An exact-size copy, so reading past the blob would be an out-of-bounds read that a
       sanitizer or the allocator's guard can catch. */
    unsigned char *blob = malloc(n ? n : 1);
    if (!blob) return 2;
    memcpy(blob, b + at, n);
    at += (n + 3) & ~(size_t)3;
    wakesteer_blob_info info;
    memset(&info, 0xA5, sizeof info);
    wakesteer_error v = wakesteer_blob_validate(blob, n, &info);
    printf("V %u %d %d\n", (unsigned)i, (int)v, v == WAKESTEER_ERROR_OK ? (int)info.kind : 0);
    unsigned n_turbines = v == WAKESTEER_ERROR_OK ? info.n_turbines : 1;
    for (unsigned t = 0; t < n_turbines && t < 4; t++) {
      wakesteer_error e = wakesteer_controller_init(&ctrl, sizeof ctrl, blob, n, t);
      unsigned bad = 0;
      if (e == WAKESTEER_ERROR_OK) {
        if (v != WAKESTEER_ERROR_OK) bad = 1000001; /* init accepted what validate refused */
        else bad = limit_violations(&ctrl, &info, &tr, t);
      } else {
        /* A refused init leaves no controller behind. */
        wakesteer_sample s = {10.0f, 270.0f, 0.0f};
        wakesteer_command c;
        if (wakesteer_controller_step(&ctrl, &s, &c) != WAKESTEER_ERROR_NOT_INITIALIZED) bad = 1000002;
      }
      printf("I %u %u %d %u\n", (unsigned)i, t, (int)e, bad);
    }
    free(blob);
  }
  free(tb);
  free(b);
  return 0;
}

static int failures = 0;

static void expect(const char *what, wakesteer_error got, wakesteer_error want) {
  if (got == want) {
    printf("OK %s: %s\n", what, wakesteer_error_name(got));
  } else {
    printf("FAIL %s: got %s, want %s\n", what, wakesteer_error_name(got), wakesteer_error_name(want));
    failures++;
  }
}

static void check(const char *what, int ok) {
  printf("%s %s\n", ok ? "OK" : "FAIL", what);
  if (!ok) failures++;
}

static int run_hostile(const char *blob_path) {
  size_t blob_len;
  unsigned char *blob = read_file(blob_path, &blob_len);
  static wakesteer_controller_storage st;
  static wakesteer_controller_storage st2;
  unsigned char *raw = (unsigned char *)&st2;
  wakesteer_sample s = {10.0f, 270.0f, 1.0f};
  wakesteer_command c;
  wakesteer_blob_info info;

  check("abi version matches the header", wakesteer_abi_version() == WAKESTEER_ABI_VERSION);
  check("state fits WAKESTEER_CONTROLLER_SIZE",
        wakesteer_controller_size() > 0 && wakesteer_controller_size() <= WAKESTEER_CONTROLLER_SIZE);
  check("storage type has the size and alignment constants",
        sizeof(wakesteer_controller_storage) == WAKESTEER_CONTROLLER_SIZE &&
            ((uintptr_t)&st % WAKESTEER_CONTROLLER_ALIGN) == 0);
  printf("SIZE %u\n", (unsigned)wakesteer_controller_size());

  /* Null pointers, every function. */
  expect("validate(NULL blob)", wakesteer_blob_validate(NULL, blob_len, &info), WAKESTEER_ERROR_NULL_POINTER);
  expect("validate(NULL info) is allowed", wakesteer_blob_validate(blob, blob_len, NULL), WAKESTEER_ERROR_OK);
  expect("init(NULL storage)", wakesteer_controller_init(NULL, sizeof st, blob, blob_len, 0),
         WAKESTEER_ERROR_NULL_POINTER);
  expect("init(NULL blob)", wakesteer_controller_init(&st, sizeof st, NULL, blob_len, 0),
         WAKESTEER_ERROR_NULL_POINTER);
  expect("step(NULL ctrl)", wakesteer_controller_step(NULL, &s, &c), WAKESTEER_ERROR_NULL_POINTER);
  expect("command(NULL ctrl)", wakesteer_controller_command(NULL, &c), WAKESTEER_ERROR_NULL_POINTER);
  expect("reset(NULL)", wakesteer_controller_reset(NULL), WAKESTEER_ERROR_NULL_POINTER);
  expect("release(NULL)", wakesteer_controller_release(NULL), WAKESTEER_ERROR_NULL_POINTER);

  /* Storage never initialised (zeroed, then garbage). */
  memset(&st, 0, sizeof st);
  expect("step(zeroed storage)", wakesteer_controller_step(&st, &s, &c), WAKESTEER_ERROR_NOT_INITIALIZED);
  memset(&st, 0xA5, sizeof st);
  expect("step(garbage storage)", wakesteer_controller_step(&st, &s, &c), WAKESTEER_ERROR_NOT_INITIALIZED);
  expect("command(garbage storage)", wakesteer_controller_command(&st, &c), WAKESTEER_ERROR_NOT_INITIALIZED);
  expect("reset(garbage storage)", wakesteer_controller_reset(&st), WAKESTEER_ERROR_NOT_INITIALIZED);

  /* Short and misaligned storage. */
  expect("init(storage 0 bytes)", wakesteer_controller_init(&st, 0, blob, blob_len, 0),
         WAKESTEER_ERROR_STORAGE_TOO_SMALL);
  expect("init(storage one byte short)",
         wakesteer_controller_init(&st, WAKESTEER_CONTROLLER_SIZE - 1, blob, blob_len, 0),
         WAKESTEER_ERROR_STORAGE_TOO_SMALL);
  for (int off = 1; off < WAKESTEER_CONTROLLER_ALIGN; off++) {
    char what[64];
    snprintf(what, sizeof what, "init(storage misaligned by %d)", off);
    expect(what, wakesteer_controller_init(raw + off, sizeof st2 - (size_t)off, blob, blob_len, 0),
           WAKESTEER_ERROR_MISALIGNED);
    snprintf(what, sizeof what, "step(ctrl misaligned by %d)", off);
    expect(what, wakesteer_controller_step(raw + off, &s, &c), WAKESTEER_ERROR_MISALIGNED);
  }

  /* A good controller, then misuse of its other arguments. */
  expect("init(turbine 0)", wakesteer_controller_init(&st, sizeof st, blob, blob_len, 0), WAKESTEER_ERROR_OK);
  expect("command before the first step", wakesteer_controller_command(&st, &c), WAKESTEER_ERROR_OK);
  check("initial command is 0 deg, warming up, action 0",
        c.yaw_offset_deg == 0.0f && c.status == WAKESTEER_STATUS_WARMING_UP && c.action == 0.0f);
  expect("step(NULL sample)", wakesteer_controller_step(&st, NULL, &c), WAKESTEER_ERROR_NULL_POINTER);
  expect("command(NULL out)", wakesteer_controller_command(&st, NULL), WAKESTEER_ERROR_NULL_POINTER);
  {
    uint32_t words[8];
    unsigned char *w = (unsigned char *)words;
    memcpy(w + 1, &s, sizeof s);
    expect("step(misaligned sample)", wakesteer_controller_step(&st, (const wakesteer_sample *)(w + 1), &c),
           WAKESTEER_ERROR_MISALIGNED);
    expect("step(misaligned out)", wakesteer_controller_step(&st, &s, (wakesteer_command *)(w + 2)),
           WAKESTEER_ERROR_MISALIGNED);
    expect("command(misaligned out)", wakesteer_controller_command(&st, (wakesteer_command *)(w + 1)),
           WAKESTEER_ERROR_MISALIGNED);
    expect("validate(misaligned info)",
           wakesteer_blob_validate(blob, blob_len, (wakesteer_blob_info *)(w + 4)), WAKESTEER_ERROR_MISALIGNED);
  }
  expect("step(NULL out) is allowed", wakesteer_controller_step(&st, &s, NULL), WAKESTEER_ERROR_OK);
  expect("command after a step", wakesteer_controller_command(&st, &c), WAKESTEER_ERROR_OK);
  check("that step's status is warming up", c.status == WAKESTEER_STATUS_WARMING_UP);

  /* Hostile sample values: sensor faults, every command finite and within limits. */
  expect("validate", wakesteer_blob_validate(blob, blob_len, &info), WAKESTEER_ERROR_OK);
  {
    const float specials[] = {NAN, -NAN, INFINITY, -INFINITY, 1e38f, -1e38f, 1e-45f, -0.0f, 400.0f, -5.0f};
    const unsigned n = sizeof specials / sizeof specials[0];
    float prev = c.yaw_offset_deg;
    float max_step = info.yaw_rate_deg_s * info.control_interval_s;
    int ok = 1, faults = 0;
    for (unsigned i = 0; i < n * n * n; i++) {
      wakesteer_sample h = {specials[i % n], specials[(i / n) % n],
                            specials[(i / (n * n)) % n]};
      if (i % 7 == 0) h.wind_speed_ms = 9.0f; /* some mixtures with valid fields */
      if (wakesteer_controller_step(&st, &h, &c) != WAKESTEER_ERROR_OK) ok = 0;
      float y = c.yaw_offset_deg;
      if (!isfinite(y) || y < info.yaw_min_deg || y > info.yaw_max_deg ||
          fabsf(y - prev) > max_step * (1.0f + 1e-6f) + 1e-5f)
        ok = 0;
      if (c.status == WAKESTEER_STATUS_SENSOR_FAULT) faults++;
      prev = y;
    }
    check("hostile samples: every command finite, in range, rate-limited", ok);
    check("hostile samples: sensor faults reported", faults > 0);
  }
  expect("reset", wakesteer_controller_reset(&st), WAKESTEER_ERROR_OK);
  expect("command after reset", wakesteer_controller_command(&st, &c), WAKESTEER_ERROR_OK);
  check("reset: 0 deg, warming up", c.yaw_offset_deg == 0.0f && c.status == WAKESTEER_STATUS_WARMING_UP);
  expect("release", wakesteer_controller_release(&st), WAKESTEER_ERROR_OK);
  expect("step after release", wakesteer_controller_step(&st, &s, &c), WAKESTEER_ERROR_NOT_INITIALIZED);
  expect("release twice", wakesteer_controller_release(&st), WAKESTEER_ERROR_NOT_INITIALIZED);

  /* Blob arguments. */
  expect("init(turbine 255: no actor)", wakesteer_controller_init(&st, sizeof st, blob, blob_len, 255),
         WAKESTEER_ERROR_NO_ACTOR);
  expect("init(turbine 300)", wakesteer_controller_init(&st, sizeof st, blob, blob_len, 300),
         WAKESTEER_ERROR_NO_ACTOR);
  expect("step after a failed init", wakesteer_controller_step(&st, &s, &c), WAKESTEER_ERROR_NOT_INITIALIZED);
  expect("init(blob length SIZE_MAX)", wakesteer_controller_init(&st, sizeof st, blob, SIZE_MAX, 0),
         WAKESTEER_ERROR_INVALID_ARGUMENT);
  expect("validate(blob length SIZE_MAX)", wakesteer_blob_validate(blob, SIZE_MAX, &info),
         WAKESTEER_ERROR_INVALID_ARGUMENT);
  {
    /* Storage that overlaps the blob (inside it, or straddling its start) is refused
       before anything is written. */
    unsigned char *both = malloc(blob_len + 2 * WAKESTEER_CONTROLLER_SIZE + 16);
    if (!both) return 2;
    unsigned char *b = both + WAKESTEER_CONTROLLER_SIZE + 8; /* 8-aligned: malloc is */
    memcpy(b, blob, blob_len);
    expect("init(storage inside the blob)",
           wakesteer_controller_init(b + 64, WAKESTEER_CONTROLLER_SIZE, b, blob_len, 0),
           WAKESTEER_ERROR_INVALID_ARGUMENT);
    expect("init(storage straddling the blob's start)",
           wakesteer_controller_init(b - 64, WAKESTEER_CONTROLLER_SIZE, b, blob_len, 0),
           WAKESTEER_ERROR_INVALID_ARGUMENT);
    check("refused storage left the blob untouched", memcmp(b, blob, blob_len) == 0);
    expect("init(storage right before the blob)",
           wakesteer_controller_init(b - WAKESTEER_CONTROLLER_SIZE - 8, WAKESTEER_CONTROLLER_SIZE, b, blob_len, 0),
           WAKESTEER_ERROR_OK);
    free(both);
  }
  expect("validate(blob length 0)", wakesteer_blob_validate(blob, 0, &info), WAKESTEER_ERROR_BLOB_TRUNCATED);
  expect("validate(blob length one short)", wakesteer_blob_validate(blob, blob_len - 1, &info),
         WAKESTEER_ERROR_BLOB_TRUNCATED);
  {
    unsigned char *shifted = malloc(blob_len + 8);
    if (!shifted) return 2;
    memcpy(shifted + 1, blob, blob_len);
    expect("validate(blob misaligned by 1)", wakesteer_blob_validate(shifted + 1, blob_len, &info),
           WAKESTEER_ERROR_BLOB_MISALIGNED);
    expect("init(blob misaligned by 1)", wakesteer_controller_init(&st, sizeof st, shifted + 1, blob_len, 0),
           WAKESTEER_ERROR_BLOB_MISALIGNED);
    free(shifted);
  }

  /* Names: every code has its own, an unknown code a fixed one. */
  {
    const int codes[] = {0, 1, 2, 3, 4, 5, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19,
                         20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 40, 41};
    const unsigned n = sizeof codes / sizeof codes[0];
    int ok = 1;
    for (unsigned i = 0; i < n; i++) {
      const char *a = wakesteer_error_name(codes[i]);
      if (!a || strncmp(a, "WAKESTEER_ERROR_", 16) != 0 || strcmp(a, "WAKESTEER_ERROR_UNKNOWN_CODE") == 0) ok = 0;
      for (unsigned j = 0; j < i; j++)
        if (strcmp(a, wakesteer_error_name(codes[j])) == 0) ok = 0;
    }
    check("every error code has its own name", ok);
    check("WAKESTEER_ERROR_OK is named",
          strcmp(wakesteer_error_name(WAKESTEER_ERROR_OK), "WAKESTEER_ERROR_OK") == 0);
    check("unknown codes are named UNKNOWN_CODE",
          strcmp(wakesteer_error_name(-1), "WAKESTEER_ERROR_UNKNOWN_CODE") == 0 &&
              strcmp(wakesteer_error_name(30), "WAKESTEER_ERROR_UNKNOWN_CODE") == 0 &&
              strcmp(wakesteer_error_name(INT32_MAX), "WAKESTEER_ERROR_UNKNOWN_CODE") == 0);
    check("status names",
          strcmp(wakesteer_status_name(WAKESTEER_STATUS_SENSOR_FAULT), "WAKESTEER_STATUS_SENSOR_FAULT") == 0 &&
              strcmp(wakesteer_status_name(9), "WAKESTEER_STATUS_UNKNOWN") == 0);
    check("kind names",
          strcmp(wakesteer_kind_name(WAKESTEER_KIND_DEL_SURROGATE), "WAKESTEER_KIND_DEL_SURROGATE") == 0 &&
              strcmp(wakesteer_kind_name(0), "WAKESTEER_KIND_UNKNOWN") == 0);
  }
  free(blob);
  printf("%s %d failure(s)\n", failures ? "FAILED" : "PASSED", failures);
  return failures ? 1 : 0;
}

int main(int argc, char **argv) {
  if (argc == 4 && strcmp(argv[1], "trace") == 0) return run_trace(argv[2], argv[3]);
  if (argc == 4 && strcmp(argv[1], "blobs") == 0) return run_blobs(argv[2], argv[3]);
  if (argc == 3 && strcmp(argv[1], "hostile") == 0) return run_hostile(argv[2]);
  fprintf(stderr, "usage: host_test trace BLOB TRACE | blobs BUNDLE TRACE | hostile BLOB\n");
  return 2;
}
