"""Every registered board port answers FAULT_RECORD (PROTOCOL.md "Fault record"): each board
ELF that a board.mk registers (FXL_BOARDS += name@variant) links the shared device-loop start
(firmware/boards/common/board_app.c: board_run_app adds the FAULT_RECORD handler) and the
fault record (startup.c: board_fault_get). The template is included, as it is where a new
port starts."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import BUILD, REPO, require

BOARDS = REPO / "firmware" / "boards"


def registered_boards() -> list[tuple[str, str]]:
    """(board, variant) of every FXL_BOARDS entry in the boards' board.mk files."""
    found: list[tuple[str, str]] = []
    for mk in sorted(BOARDS.glob("*/board.mk")):
        for line in mk.read_text().splitlines():
            m = re.match(r"\s*FXL_BOARDS\s*\+=\s*(.*)", line)
            if m:
                found += [tuple(e.split("@", 1)) for e in m.group(1).split()]
    return found


def function_symbols(elf: Path) -> set[str]:
    from elftools.elf.elffile import ELFFile
    with open(elf, "rb") as f:
        symtab = ELFFile(f).get_section_by_name(".symtab")
        return {s.name for s in symtab.iter_symbols() if s["st_info"]["type"] == "STT_FUNC"}


def test_template_is_registered() -> None:
    assert ("template", "m0-os") in registered_boards()


@pytest.mark.parametrize("board,variant", registered_boards())
def test_board_answers_fault_record(board: str, variant: str) -> None:
    elf = BUILD / "arm" / variant / "boards" / f"{board}.elf"
    require(elf.exists(), f"{elf} not built (make fw-boards)")
    syms = function_symbols(elf)
    assert {"board_run_app", "board_fault_get"} <= syms, (
        f"{board}: the device loop is not started by board_run_app (common/board_app.c), so "
        "FAULT_RECORD (0x60) is not answered")
