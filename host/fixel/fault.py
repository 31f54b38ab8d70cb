"""A board's last HardFault (FAULT_RECORD, 0x60) in words: the fault status bits by name.

The names and positions are those of the ARMv7-M Architecture Reference Manual (ARM DDI
0403E), B3.2.15 "Configurable Fault Status Register, CFSR" (MemManage status in bits 7:0,
BusFault status in 15:8, UsageFault status in 31:16) and B3.2.16 "HardFault Status Register,
HFSR". ARMv6-M has neither register: its boards record 0 for both.
"""
from __future__ import annotations

from typing import Any, Dict, List, Mapping

from fixel.protocol import FaultRecord

CFSR_BITS: Mapping[int, str] = {
    # MMFSR
    0: "IACCVIOL", 1: "DACCVIOL", 3: "MUNSTKERR", 4: "MSTKERR", 5: "MLSPERR", 7: "MMARVALID",
    # BFSR
    8: "IBUSERR", 9: "PRECISERR", 10: "IMPRECISERR", 11: "UNSTKERR", 12: "STKERR", 13: "LSPERR",
    15: "BFARVALID",
    # UFSR
    16: "UNDEFINSTR", 17: "INVSTATE", 18: "INVPC", 19: "NOCP", 24: "UNALIGNED", 25: "DIVBYZERO",
}
HFSR_BITS: Mapping[int, str] = {1: "VECTTBL", 30: "FORCED", 31: "DEBUGEVT"}


def bit_names(value: int, names: Mapping[int, str]) -> List[str]:
    """The set bits of value, low to high, by name; a bit the manual reserves as "bit N"."""
    return [names.get(i, f"bit {i}") for i in range(32) if value >> i & 1]


def cfsr_names(cfsr: int) -> List[str]:
    return bit_names(cfsr, CFSR_BITS)


def hfsr_names(hfsr: int) -> List[str]:
    return bit_names(hfsr, HFSR_BITS)


def _register(value: int, names: List[str]) -> str:
    return f"0x{value:08X} " + (" ".join(names) if names else "(no bit set: ARMv6-M records 0)")


SAFE_MODE_LINE = ("  mode       SAFE MODE: the board faulted on every start and now starts without its "
                  "panel (nothing is shown) until it resets; clear the record for a normal start")

PANEL_FAILED_LINE = ("  panel      FAILED: the panel did not initialise and is left out (nothing is "
                     "shown) until the board resets")


def describe(rec: FaultRecord) -> List[str]:
    """Lines for `fixel info` and `fixel fault`: the count, pc, lr and xpsr in hex, CFSR and
    HFSR with their bits by name; from a long reply also the streak and the mode, safe mode
    said in capitals (it can outlast a clear of the record, until the next reset)."""
    if not rec.count:
        lines = ["fault        none since power-up or the last clear"]
    else:
        lines = [
            f"fault        {rec.count} since power-up or the last clear; the last:",
            f"  pc         0x{rec.pc:08X}",
            f"  lr         0x{rec.lr:08X}",
            f"  xpsr       0x{rec.xpsr:08X}",
            f"  cfsr       {_register(rec.cfsr, cfsr_names(rec.cfsr))}",
            f"  hfsr       {_register(rec.hfsr, hfsr_names(rec.hfsr))}",
        ]
    if rec.streak is not None:
        lines.append(f"  streak     {rec.streak} in a row (a start that served a host ends it)")
    if rec.mode is not None:
        lines.append(SAFE_MODE_LINE if rec.safe_mode else "  mode       normal")
        if rec.panel_failed:
            lines.append(PANEL_FAILED_LINE)
    return lines


def to_json(rec: FaultRecord) -> Dict[str, Any]:
    """The record's fields as numbers, with the set bits of CFSR and HFSR by name; from a long
    reply also streak, mode, safe_mode and panel_failed (absent from a short one)."""
    out: Dict[str, Any] = {"count": rec.count, "pc": rec.pc, "lr": rec.lr, "xpsr": rec.xpsr,
                           "cfsr": rec.cfsr, "cfsr_bits": cfsr_names(rec.cfsr),
                           "hfsr": rec.hfsr, "hfsr_bits": hfsr_names(rec.hfsr)}
    if rec.streak is not None:
        out["streak"] = rec.streak
    if rec.mode is not None:
        out["mode"] = rec.mode
        out["safe_mode"] = bool(rec.safe_mode)
        out["panel_failed"] = bool(rec.panel_failed)
    return out
