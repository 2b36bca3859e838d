/* C firmware for QEMU mps2-an386 (Cortex-M4F): replays the embedded SCADA trace through one
   wakesteer controller per turbine, through the C ABI (libwakesteer.a), and prints every
   command's bits over semihosting in the Rust firmware's format, one line per (step,
   turbine): "C <step> <turbine> <yaw bits hex> <status> <action bits hex>". Exit codes as
   the Rust firmware's: 0 ok, 2 policy rejected, 3 trace malformed, 4 no actor for a trace
   column, 5 not a yaw policy. */
#include <stdint.h>

#include "semihosting.h"
#include "trace.h"
#include "wakesteer.h"

static wakesteer_controller_storage controllers[WAKESTEER_MAX_ACTORS];

int main(void) {
  const uint8_t *blob = wakesteer_policy_start;
  size_t blob_len = (size_t)(wakesteer_policy_end - wakesteer_policy_start);
  wakesteer_error e = wakesteer_blob_validate(blob, blob_len, NULL);
  if (e != WAKESTEER_ERROR_OK) {
    sh_str("ERROR policy rejected: ");
    sh_str(wakesteer_error_name(e));
    sh_char('\n');
    return 2;
  }
  fw_trace tr;
  if (fw_trace_parse(&tr) != 0) {
    sh_str("ERROR trace malformed\n");
    return 3;
  }
  uint32_t n = tr.n_turbines < WAKESTEER_MAX_ACTORS ? tr.n_turbines : WAKESTEER_MAX_ACTORS;
  for (uint32_t t = 0; t < n; t++) {
    e = wakesteer_controller_init(&controllers[t], sizeof controllers[t], blob, blob_len, t);
    if (e == WAKESTEER_ERROR_NOT_A_POLICY) {
      sh_str("ERROR not a yaw policy\n");
      return 5;
    }
    if (e != WAKESTEER_ERROR_OK) {
      sh_str("ERROR no actor for a trace column: ");
      sh_str(wakesteer_error_name(e));
      sh_char('\n');
      return 4;
    }
  }
  sh_str("BEGIN ");
  sh_dec(tr.n_samples);
  sh_char(' ');
  sh_dec(tr.n_turbines);
  sh_char('\n');
  for (uint32_t k = 0; k < tr.n_samples; k++) {
    for (uint32_t t = 0; t < n; t++) {
      wakesteer_sample s = fw_trace_sample(&tr, k, t);
      wakesteer_command c;
      e = wakesteer_controller_step(&controllers[t], &s, &c);
      if (e != WAKESTEER_ERROR_OK) {
        sh_str("ERROR step: ");
        sh_str(wakesteer_error_name(e));
        sh_char('\n');
        return 6;
      }
      sh_str("C ");
      sh_dec(k);
      sh_char(' ');
      sh_dec(t);
      sh_char(' ');
      sh_hex(fw_bits(c.yaw_offset_deg));
      sh_char(' ');
      sh_dec((uint32_t)c.status);
      sh_char(' ');
      sh_hex(fw_bits(c.action));
      sh_char('\n');
    }
  }
  sh_str("END\n");
  return 0;
}
