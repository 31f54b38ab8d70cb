@ Known instruction counts for checking tests/emu/ucount.py (host/tests/test_fw_ucount.py).
@ ARMv6-M Thumb, so the same code runs on the M0 and M3 models.
    .syntax unified
    .thumb
    .text

@ probe_loop(n), n >= 1: returns 2n in 3n + 3 instructions.
    .global probe_loop
    .type probe_loop, %function
    .thumb_func
probe_loop:
    movs r1, #0
1:  adds r1, r1, #2
    subs r0, r0, #1
    bne 1b
    mov r0, r1
    bx lr
    .size probe_loop, . - probe_loop

@ probe_call(n): calls probe_loop(n) with a 32-bit BL: 3 instructions of its own.
    .global probe_call
    .type probe_call, %function
    .thumb_func
probe_call:
    push {lr}
    bl probe_loop
    pop {pc}
    .size probe_call, . - probe_call
