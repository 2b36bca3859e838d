/* Embeds the policy blob and the SCADA trace (paths from the build: WAKESTEER_POLICY_PATH,
   WAKESTEER_TRACE_PATH), 8-byte aligned, between start and end symbols. */
  .section .rodata.wakesteer_policy, "a", %progbits
  .balign 8
  .global wakesteer_policy_start
wakesteer_policy_start:
  .incbin WAKESTEER_POLICY_PATH
  .global wakesteer_policy_end
wakesteer_policy_end:

  .section .rodata.wakesteer_trace, "a", %progbits
  .balign 8
  .global wakesteer_trace_start
wakesteer_trace_start:
  .incbin WAKESTEER_TRACE_PATH
  .global wakesteer_trace_end
wakesteer_trace_end:

  /* No executable stack. */
  .section .note.GNU-stack, "", %progbits
