"""Exact instruction counts of Cortex-M functions, emulated with unicorn.

    emu = CortexM("build/.../bench_math.elf", cpu="m0")
    result, n = emu.call("q16_mul", 0x18000, 0x20000)           # n instructions, r0 result
    ptr = emu.alloc(b"...")                                      # scratch memory for arguments
    _, n = emu.call("bench_mat4_vec4", m, v, out, measure="q16_mat4_transform_vec4")

The ELF's loadable segments are written at their run addresses (.data included, so no
startup code is needed) and the stack and scratch area live at the top of the board's RAM.
A call starts at the function with LR pointing at a stop address and ends when it returns.
Instructions are counted in a basic-block hook: each block's Thumb instructions are decoded
once for their length (a halfword whose top five bits are 0b11101, 0b11110 or 0b11111 starts
a 32-bit instruction) and the count is cached per block.

With measure=NAME only the instructions executed inside calls of NAME are counted (from
its entry until it returns to its caller), including everything it calls. This is how a
function that takes structs by value is measured through a small wrapper.
"""
from __future__ import annotations

import struct
from typing import Optional

from elftools.elf.elffile import ELFFile
from unicorn import UC_ARCH_ARM, UC_HOOK_BLOCK, UC_MODE_MCLASS, UC_MODE_THUMB, Uc
from unicorn import arm_const as A

CPU_MODELS = {
    "m0": A.UC_CPU_ARM_CORTEX_M0,
    "m3": A.UC_CPU_ARM_CORTEX_M3,
    "m4": A.UC_CPU_ARM_CORTEX_M4,
}
STOP = 0x0F000000          # mapped, never code: a call returns here
PAGE = 0x1000


def thumb_instruction_count(code: bytes) -> int:
    n = i = 0
    while i + 2 <= len(code):
        hw = code[i] | (code[i + 1] << 8)
        i += 4 if (hw >> 11) in (0x1D, 0x1E, 0x1F) else 2
        n += 1
    return n


class CortexM:
    def __init__(self, elf_path: str, cpu: str = "m3", flash: tuple[int, int] = (0, 0x40000),
                 ram: tuple[int, int] = (0x20000000, 0x10000)) -> None:
        self.uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
        self.uc.ctl_set_cpu_model(CPU_MODELS[cpu])
        self.cpu = cpu
        self.uc.mem_map(flash[0], flash[1])
        self.uc.mem_map(ram[0], ram[1])
        self.uc.mem_map(STOP, PAGE)
        self.symbols: dict[str, int] = {}
        with open(elf_path, "rb") as f:
            elf = ELFFile(f)
            for seg in elf.iter_segments():
                if seg["p_type"] == "PT_LOAD" and seg["p_filesz"]:
                    self.uc.mem_write(seg["p_vaddr"], seg.data())
            symtab = elf.get_section_by_name(".symtab")
            for sym in symtab.iter_symbols():
                if sym["st_info"]["type"] == "STT_FUNC" and sym["st_value"]:
                    self.symbols[sym.name] = sym["st_value"] & ~1
                elif sym["st_info"]["type"] == "STT_OBJECT":
                    self.symbols.setdefault(sym.name, sym["st_value"])
        self.ram_end = ram[0] + ram[1]
        self.stack_top = self.ram_end - 16
        # Scratch for arguments: 8 KB below a 16 KB stack.
        self.scratch_base = self.ram_end - 0x6000
        self.scratch_next = self.scratch_base
        self._blocks: dict[tuple[int, int], int] = {}
        self._count = 0
        self._measure: Optional[int] = None
        self._inside = False
        self._ret = 0
        self.uc.hook_add(UC_HOOK_BLOCK, self._on_block)

    # -- memory helpers -----------------------------------------------------------------
    def alloc(self, data: bytes | int) -> int:
        size = data if isinstance(data, int) else len(data)
        addr = self.scratch_next
        self.scratch_next += (size + 7) & ~7
        if self.scratch_next > self.ram_end - 0x4000:
            raise MemoryError("scratch area exhausted")
        if not isinstance(data, int):
            self.uc.mem_write(addr, data)
        return addr

    def reset_scratch(self) -> None:
        self.scratch_next = self.scratch_base

    def write_i32(self, addr: int, values: list[int]) -> None:
        self.uc.mem_write(addr, struct.pack(f"<{len(values)}i", *values))

    def read_i32(self, addr: int, n: int) -> list[int]:
        return list(struct.unpack(f"<{n}i", bytes(self.uc.mem_read(addr, 4 * n))))

    def write_f32(self, addr: int, values: list[float]) -> None:
        self.uc.mem_write(addr, struct.pack(f"<{len(values)}f", *values))

    def read_f32(self, addr: int, n: int) -> list[float]:
        return list(struct.unpack(f"<{n}f", bytes(self.uc.mem_read(addr, 4 * n))))

    def address(self, name: str) -> int:
        try:
            return self.symbols[name]
        except KeyError:
            raise KeyError(f"no function {name} in the ELF") from None

    # -- counting -----------------------------------------------------------------------
    def _on_block(self, uc: Uc, address: int, size: int, _user: object) -> None:
        if self._measure is not None:
            if not self._inside:
                if address != self._measure:
                    return
                self._inside = True
                self._ret = uc.reg_read(A.UC_ARM_REG_LR) & ~1
            elif address == self._ret:
                self._inside = False
                return
        key = (address, size)
        n = self._blocks.get(key)
        if n is None:
            n = thumb_instruction_count(bytes(uc.mem_read(address, size)))
            self._blocks[key] = n
        self._count += n

    def call(self, name: str, *args: int, measure: Optional[str] = None,
             limit: int = 50_000_000) -> tuple[int, int]:
        """Calls NAME with up to four word arguments; returns (r0, instructions)."""
        if len(args) > 4:
            raise ValueError("at most four register arguments")
        regs = [A.UC_ARM_REG_R0, A.UC_ARM_REG_R1, A.UC_ARM_REG_R2, A.UC_ARM_REG_R3]
        for reg, value in zip(regs, args):
            self.uc.reg_write(reg, value & 0xFFFFFFFF)
        self.uc.reg_write(A.UC_ARM_REG_SP, self.stack_top)
        self.uc.reg_write(A.UC_ARM_REG_LR, STOP | 1)
        self._count = 0
        self._measure = self.address(measure) if measure else None
        self._inside = False
        self.uc.emu_start(self.address(name) | 1, STOP, count=limit)
        if self.uc.reg_read(A.UC_ARM_REG_PC) & ~1 != STOP:
            raise RuntimeError(f"{name} did not return within {limit} instructions")
        if measure and self._count == 0:
            raise RuntimeError(f"{measure} was not called by {name}")
        return self.uc.reg_read(A.UC_ARM_REG_R0), self._count
