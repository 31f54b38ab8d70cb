"""The M0 build is really checked on an ARMv6-M core: QEMU's lm3s6965evb with -cpu cortex-m0
rejects Cortex-M3 code (Thumb-2 instructions such as UDIV, SMULL fault), so the same test
program built for the M3 fails there while its M0 build passes."""
from __future__ import annotations

import sys

from conftest import BUILD, REPO, require, require_tool

sys.path.insert(0, str(REPO / "tests" / "emu"))

M3_ELF = BUILD / "arm" / "m3-o2" / "qemu" / "test_q16.elf"
M0_ELF = BUILD / "arm" / "m0-os" / "qemu" / "test_q16.elf"


def test_cortex_m0_core_rejects_m3_code() -> None:
    require_tool("qemu-system-arm")
    require(M3_ELF.exists() and M0_ELF.exists(), "the semihosted math tests are not built")
    from qemu import run_semihosted
    rc_m0, out_m0 = run_semihosted(str(M0_ELF), cpu="cortex-m0", timeout=240)
    assert rc_m0 == 0, out_m0[-2000:]
    assert "test_q16:" in out_m0 and " 0 failed" in out_m0
    rc_m3, out_m3 = run_semihosted(str(M3_ELF), cpu="cortex-m0", timeout=60)
    assert rc_m3 != 0 and "test_q16:" not in out_m3
