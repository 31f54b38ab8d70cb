"""A board without a debugger tells the next host that it faulted. The lm3s6965evb firmware
built with tests/emu/fault_probe.c executes an undefined instruction at its first start; the
HardFault handler (firmware/boards/common/startup.c) records pc, lr, xpsr (and on the
Cortex-M3 CFSR and HFSR) in the top 48 bytes of RAM and resets the board, which then runs
the device loop. The host connects afterwards and reads the record with FAULT_RECORD (0x60,
PROTOCOL.md), on the M3 build and on the M0 build with -cpu cortex-m0: with raw frames, with
Device.fault_record, and with `fixel info` and `fixel fault --json --clear`. A panel whose
init fails is left out and reported in the record's mode. The boot record
kept below it makes every reset start a new session, on the lm3s6965evb and the mps2-an385."""
from __future__ import annotations

import json
import struct
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Dict, Optional

import pytest

from conftest import BUILD, REPO, require, require_tool

if TYPE_CHECKING:
    from fixel.api import Device

sys.path.insert(0, str(REPO / "tests" / "emu"))

BUILDS = {
    "m3": (BUILD / "arm" / "m3-os" / "emu" / "fault_probe.elf", None),
    "m0": (BUILD / "arm" / "m0-os" / "emu" / "fault_probe.elf", "cortex-m0"),
}
FAULT_RECORD = 0x60
FEAT_FAULT = 1 << 6
FEAT_FAULT_LONG = 1 << 7  # FAULT_RECORD flags bit 1 understood
CFSR_UNDEFINSTR = 1 << 16
HFSR_FORCED = 1 << 30


def symbol(elf: str, name: str) -> tuple[int, int]:
    """(address, size) of a function in the ELF."""
    from elftools.elf.elffile import ELFFile
    with open(elf, "rb") as f:
        for sym in ELFFile(f).get_section_by_name(".symtab").iter_symbols():
            if sym.name == name:
                return sym["st_value"] & ~1, sym["st_size"]
    raise KeyError(name)


def fault_record(dev: Device, clear: bool = False) -> Dict[str, int]:
    reply = dev.link.send(FAULT_RECORD, struct.pack("<I", 1 if clear else 0), reply=True)
    assert reply is not None and reply.type == FAULT_RECORD | 0x80
    names = ("count", "pc", "lr", "xpsr", "cfsr", "hfsr")
    return dict(zip(names, struct.unpack("<6I", reply.payload)))


@pytest.mark.parametrize("which", ["m3", "m0"])
def test_fault_is_reported_after_the_reset(which: str, capsys: pytest.CaptureFixture) -> None:
    require_tool("qemu-system-arm")
    elf, cpu = BUILDS[which]
    require(elf.exists(), f"{elf} not built (make {elf.relative_to(REPO)})")
    from fixel import protocol as P
    from fixel.api import Device
    from fixel.cli import main
    from qemu import Board
    start, size = symbol(str(elf), "fault_probe_fault")
    with Board(str(elf), machine="lm3s6965evb", cpu=cpu) as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            assert dev.link.info is not None
            assert dev.link.info.features & FEAT_FAULT
            assert dev.link.info.features & FEAT_FAULT_LONG
            rec = fault_record(dev)
            long = dev.link.send(FAULT_RECORD, struct.pack("<I", FAULT_LONG), reply=True)
            api = dev.fault_record()  # fixel.api, as the raw frames read it
        # the CLI on the same board (a second connection: the record is still there)
        port = ["--port", board.url, "--timeout", "20"]
        assert main(["info", *port]) == 0
        info_out = capsys.readouterr().out
        assert main(["fault", "--json", "--clear", *port]) == 0
        cli = json.loads(capsys.readouterr().out)
        with Device.connect(board.url, connect_timeout=20) as dev:
            after: Optional[dict[str, int]] = fault_record(dev)
            api_after = dev.fault_record()
    assert rec["count"] == 1, rec
    # one fault, then a start in normal mode whose first frame ended the streak
    assert long is not None and struct.unpack("<8I", long.payload)[6:] == (0, 0)
    assert start <= rec["pc"] < start + size, (f"pc {rec['pc']:#x} is not in fault_probe_fault "
                                               f"({start:#x}..{start + size:#x})")
    assert rec["xpsr"] & 0x1FF == 0, "the fault was taken in thread mode"
    assert rec["xpsr"] & (1 << 24), "Thumb bit"
    if which == "m3":
        assert rec["cfsr"] & CFSR_UNDEFINSTR and rec["hfsr"] & HFSR_FORCED, rec
    else:
        assert rec["cfsr"] == 0 and rec["hfsr"] == 0, "ARMv6-M has no fault status registers"
    assert after == {"count": 0, "pc": 0, "lr": 0, "xpsr": 0, "cfsr": 0, "hfsr": 0}
    # the API's record, the CLI's and the raw frames' agree, the bits decoded by name
    assert api == P.FaultRecord(**rec, streak=0, mode=0) and api.safe_mode is False
    assert api_after == P.FaultRecord(streak=0, mode=0)
    assert {k: cli[k] for k in rec} == rec
    assert (cli["streak"], cli["safe_mode"]) == (0, False)
    assert "  mode       normal" in info_out
    bits = (["UNDEFINSTR"], ["FORCED"]) if which == "m3" else ([], [])
    assert (cli["cfsr_bits"], cli["hfsr_bits"]) == bits
    assert any(line.startswith("features") and "fault" in line for line in info_out.splitlines())
    assert f"  pc         0x{rec['pc']:08X}" in info_out
    assert f"  lr         0x{rec['lr']:08X}" in info_out
    assert f"  xpsr       0x{rec['xpsr']:08X}" in info_out
    cfsr_line = f"  cfsr       0x{rec['cfsr']:08X} " + ("UNDEFINSTR" if which == "m3" else "(no bit set")
    assert cfsr_line in info_out, info_out


LOOP_BUILDS = {
    "m3": (BUILD / "arm" / "m3-os" / "emu" / "fault_loop_probe.elf", None),
    "m0": (BUILD / "arm" / "m0-os" / "emu" / "fault_loop_probe.elf", "cortex-m0"),
}
SAFE_AFTER = 3  # BOARD_FAULT_SAFE_AFTER, firmware/boards/common/cortexm.h
FAULT_LONG = 2  # FAULT_RECORD flags bit 1: also streak and mode


@pytest.mark.parametrize("which", ["m3", "m0"])
def test_board_faulting_on_every_start_stays_up_in_safe_mode(
        which: str, capsys: pytest.CaptureFixture) -> None:
    """tests/emu/fault_loop_probe.c faults in the panel bring-up on every start. After
    SAFE_AFTER faults in a row the board starts without it (safe mode) and answers HELLO,
    FAULT_RECORD and the scene messages instead of resetting for ever. Device.fault_record,
    `fixel fault` and `fixel info` say the board is in safe mode (HELLO_INFO feature bit 7:
    the long reply asked for), before and after the record is cleared."""
    require_tool("qemu-system-arm")
    elf, cpu = LOOP_BUILDS[which]
    require(elf.exists(), f"{elf} not built (make {elf.relative_to(REPO)})")
    from fixel.api import Device
    from fixel.cli import main
    from qemu import Board
    start, size = symbol(str(elf), "fault_loop_probe_fault")
    port = ["--timeout", "20", "--port"]
    with Board(str(elf), machine="lm3s6965evb", cpu=cpu) as board:
        assert main(["fault", "--json", *port, board.url]) == 0
        cli = json.loads(capsys.readouterr().out)
        with Device.connect(board.url, connect_timeout=20) as dev:
            assert dev.info.features & FEAT_FAULT_LONG
            api = dev.fault_record()
            short = fault_record(dev)
            reply = dev.link.send(FAULT_RECORD, struct.pack("<I", FAULT_LONG), reply=True)
            assert reply is not None and len(reply.payload) == 32
            words = struct.unpack("<8I", reply.payload)
            dev.draw()  # the device loop runs; the panel is left out
            dev.link.send(FAULT_RECORD, struct.pack("<I", 1), reply=True)
            reply = dev.link.send(FAULT_RECORD, struct.pack("<I", FAULT_LONG), reply=True)
            assert reply is not None
            cleared = struct.unpack("<8I", reply.payload)
            api_cleared = dev.fault_record()
        assert main(["info", *port, board.url]) == 0
        info_out = capsys.readouterr().out
    assert short["count"] == SAFE_AFTER, short
    assert start <= short["pc"] < start + size
    assert words[:6] == tuple(short.values())
    assert words[6:] == (SAFE_AFTER, 1), "streak, mode bit 0 (safe)"
    # cleared: the record is gone, safe mode lasts until the next reset
    assert cleared == (0, 0, 0, 0, 0, 0, 0, 1)
    # the host library reads the same and says it
    assert (api.count, api.pc, api.streak, api.mode, api.safe_mode) == (
        SAFE_AFTER, short["pc"], SAFE_AFTER, 1, True)
    assert (cli["count"], cli["streak"], cli["safe_mode"]) == (SAFE_AFTER, SAFE_AFTER, True)
    assert (api_cleared.count, api_cleared.streak, api_cleared.safe_mode) == (0, 0, True)
    assert "fault_streak" in info_out
    assert any(line.startswith("  mode       SAFE MODE") for line in info_out.splitlines()), info_out


PANEL_FAIL_BUILDS = {
    "m3": (BUILD / "arm" / "m3-os" / "emu" / "panel_fail_probe.elf", None),
    "m0": (BUILD / "arm" / "m0-os" / "emu" / "panel_fail_probe.elf", "cortex-m0"),
}
MODE_PANEL = 2  # FAULT_RECORD mode bit 1: the panel failed its bring-up


@pytest.mark.parametrize("which", ["m3", "m0"])
def test_panel_that_fails_init_is_reported_and_not_driven(
        which: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """tests/emu/panel_fail_probe.c: ssd0323_init clears the OLED and then returns a bus
    error. The board must not draw on a panel it could not bring up (the OLED stays black
    after a scene is streamed) and must say why: FAULT_RECORD's long reply sets mode bit 1
    (no fault, not safe mode), which Device.fault_record, `fixel fault` and `fixel info`
    show."""
    require_tool("qemu-system-arm")
    elf, cpu = PANEL_FAIL_BUILDS[which]
    require(elf.exists(), f"{elf} not built (make {elf.relative_to(REPO)})")
    from fixel.api import Device
    from fixel.cli import main
    from qemu import Board, read_ppm
    from scenes import stream_test_scene
    port = ["--timeout", "20", "--port"]
    with Board(str(elf), machine="lm3s6965evb", cpu=cpu) as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            reply = dev.link.send(FAULT_RECORD, struct.pack("<I", FAULT_LONG), reply=True)
            assert reply is not None and len(reply.payload) == 32
            words = struct.unpack("<8I", reply.payload)
            stream_test_scene(dev, dev.width / dev.height)  # the device loop still runs
            shot = tmp_path / "panel.ppm"
            board.screendump(str(shot))
            api = dev.fault_record()
        assert main(["fault", "--json", *port, board.url]) == 0
        cli = json.loads(capsys.readouterr().out)
        assert main(["info", *port, board.url]) == 0
        info_out = capsys.readouterr().out
    assert words == (0, 0, 0, 0, 0, 0, 0, MODE_PANEL), "no fault; mode: panel failed, not safe"
    _, _, px = read_ppm(str(shot))
    assert not any(px), "the board drew on a panel whose init failed"
    assert (api.count, api.mode, api.safe_mode, api.panel_failed) == (0, MODE_PANEL, False, True)
    assert (cli["count"], cli["safe_mode"], cli["panel_failed"]) == (0, False, True)
    assert any(line.startswith("  panel      FAILED") for line in info_out.splitlines()), info_out


PANEL_STUCK_BUILDS = {
    "m3": (BUILD / "arm" / "m3-os" / "emu" / "panel_stuck_probe.elf", None),
    "m0": (BUILD / "arm" / "m0-os" / "emu" / "panel_stuck_probe.elf", "cortex-m0"),
}


@pytest.mark.parametrize("which", ["m3", "m0"])
def test_panel_whose_bus_wedges_is_reported_in_stats(
        which: str, capsys: pytest.CaptureFixture) -> None:
    """tests/emu/panel_stuck_probe.c: the OLED comes up, then SSI0 stops shifting bytes. Each
    flush then fails in the board's bounded send loop (HAL_BUS_EIO) instead of hanging the
    board, the driver counts it in its errors, and the host reads them as STATS
    panel_errors, through Device.stats and `fixel stats`. FAULT_RECORD's mode stays 0: the
    bring-up went well."""
    require_tool("qemu-system-arm")
    elf, cpu = PANEL_STUCK_BUILDS[which]
    require(elf.exists(), f"{elf} not built (make {elf.relative_to(REPO)})")
    from fixel.api import Device
    from fixel.cli import main
    from qemu import Board
    from scenes import stream_test_scene
    with Board(str(elf), machine="lm3s6965evb", cpu=cpu) as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            stream_test_scene(dev, dev.width / dev.height)
            stats = dev.stats()
            reply = dev.link.send(FAULT_RECORD, struct.pack("<I", FAULT_LONG), reply=True)
            assert reply is not None
            words = struct.unpack("<8I", reply.payload)
        assert main(["stats", "--json", "--timeout", "20", "--port", board.url]) == 0
        cli = json.loads(capsys.readouterr().out)
    assert stats["frames"] >= 1, stats
    assert "panel_errors" in stats, f"STATS does not report the failed flushes: {stats}"
    # every flush of every frame failed: at least one a band
    assert stats["panel_errors"] >= stats["frames"], stats
    assert cli["panel_errors"] >= stats["panel_errors"], cli
    assert words[7] == 0, f"mode {words[7]}: the panel's bring-up succeeded"


RESET_BUILDS = {
    "lm3s-m3": (BUILD / "arm" / "m3-os" / "boards" / "lm3s6965evb.elf", "lm3s6965evb", None),
    "lm3s-m0": (BUILD / "arm" / "m0-os" / "boards" / "lm3s6965evb.elf", "lm3s6965evb",
                "cortex-m0"),
    "mps2": (BUILD / "arm" / "m3-o2" / "boards" / "mps2-an385.elf", "mps2-an385", None),
}
RESETS = 4


@pytest.mark.parametrize("which", sorted(RESET_BUILDS))
def test_every_reset_starts_a_new_session(which: str) -> None:
    """A reset (QMP system_reset: the core and the devices start again, RAM is kept) must
    show as a new session, or the host would take the empty scene for the one it sent. With
    -icount every start runs the same instructions, so the cycle count the session was seeded
    with is the same each time: only the boot record kept below the fault record (the boot
    count, the session before) tells the starts apart."""
    require_tool("qemu-system-arm")
    elf, machine, cpu = RESET_BUILDS[which]
    require(elf.exists(), f"{elf} not built (make fw-boards)")
    from fixel.api import Device
    from qemu import Board
    sessions = []
    with Board(str(elf), machine=machine, cpu=cpu, icount=True) as board:
        for _ in range(RESETS + 1):
            with Device.connect(board.url, connect_timeout=20) as dev:
                assert dev.link.info is not None
                sessions.append(dev.link.info.session)
            board.qmp("system_reset")
    text = [f"{s:04x}" for s in sessions]
    assert all(sessions), text
    assert all(a != b for a, b in zip(sessions, sessions[1:])), f"a reset kept its session: {text}"
    assert len(set(sessions)) == len(sessions), f"a session came back: {text}"
