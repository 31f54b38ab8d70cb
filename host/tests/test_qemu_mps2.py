"""End to end on QEMU's mps2-an385 (Cortex-M3, 4 MB RAM): the device loop renders 320x240
RGB565 in 16-row bands into a framebuffer in RAM. READBACK over the UART must equal the
simulator's render of the same scene, and the framebuffer itself (read with QMP pmemsave)
must hold the same pixels, so the flush path and READBACK agree."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from conftest import BUILD, REPO, require, require_tool

sys.path.insert(0, str(REPO / "tests" / "emu"))

ELF = BUILD / "arm" / "m3-o2" / "boards" / "mps2-an385.elf"
SIM = Path(os.environ.get("FIXEL_SIM", BUILD / "o2" / "fixel-sim"))
W, H = 320, 240


def _framebuffer_symbol() -> tuple[int, int]:
    from elftools.elf.elffile import ELFFile
    with open(ELF, "rb") as f:
        sym = ELFFile(f).get_section_by_name(".symtab").get_symbol_by_name("board_framebuffer")
    assert sym, "board_framebuffer not in the ELF"
    return int(sym[0]["st_value"]), int(sym[0]["st_size"])


def test_readback_and_framebuffer_equal_simulator() -> None:
    require_tool("qemu-system-arm")
    require(ELF.exists(), f"{ELF} not built (make fw needs arm-none-eabi-gcc)")
    require(SIM.exists(), f"{SIM} not built")
    from fixel.api import Device
    from qemu import Board
    from scenes import stream_test_scene

    with Device.connect(f"sim://?width={W}&height={H}&format=rgb565&band_rows=16&max_payload=4096") as sim:
        stream_test_scene(sim, W / H)
        want = sim.readback()

    addr, size = _framebuffer_symbol()
    assert size == W * H * 2
    with Board(str(ELF), machine="mps2-an385") as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            assert (dev.width, dev.height, dev.info.pixel_format) == (W, H, 0)
            stream_test_scene(dev, W / H)
            got = dev.readback()
            fb = np.frombuffer(board.memsave(addr, size), dtype="<u2").reshape(H, W)

    assert len(np.unique(want.reshape(-1, 3), axis=0)) > 20, "the scene drew too little to prove anything"
    diff = np.any(got != want, axis=2)
    assert not diff.any(), (f"{int(diff.sum())} pixels differ from the simulator, first at "
                            f"{tuple(int(v) for v in np.argwhere(diff)[0])}")
    # The RAM framebuffer (RGB565, low byte first) holds what READBACK returned.
    r, g, b = (fb >> 11) & 31, (fb >> 5) & 63, fb & 31
    assert np.array_equal(r, got[:, :, 0] >> 3)
    assert np.array_equal(g, got[:, :, 1] >> 2)
    assert np.array_equal(b, got[:, :, 2] >> 3)


def test_bytes_past_the_window_do_not_wedge_the_link() -> None:
    """A host that sends more than the credit window (a retransmission while the device is
    still busy with the first copy, PROTOCOL.md Timeouts) fills the ring. The receive
    interrupt is masked then, and the byte left in the UART must still be taken once the ring
    has room: QEMU holds back everything after it until it is read, so a byte never taken
    stops the link for good. Pipelined full redraws keep the device busy while a burst of
    three windows arrives; the STATS at its end must be answered."""
    require_tool("qemu-system-arm")
    require(ELF.exists(), f"{ELF} not built (make fw needs arm-none-eabi-gcc)")
    import struct
    import time

    from fixel import protocol as P
    from fixel.api import Device
    from qemu import Board
    from scenes import stream_test_scene

    with Board(str(ELF), machine="mps2-an385") as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            stream_test_scene(dev, W / H)
            link = dev.link
            seq = link.next_seq
            burst = b""
            while len(burst) < 3 * link.window:
                for typ, payload in ((P.SET_STATE, P.pack_state([(3, 1)])),
                                     (P.DRAW_FRAME, struct.pack("<I", 0))):
                    burst += b"\x00" + P.Frame(typ, payload, link.session, seq).encode()
                    seq = (seq + 1) & 0xFFFF
            stats_seq = seq
            burst += b"\x00" + P.Frame(P.STATS, b"", link.session, stats_seq).encode()
            dev.transport.write(burst)
            reader = P.FrameReader()
            deadline = time.monotonic() + 30.0
            answered = False
            while not answered and time.monotonic() < deadline:
                for f in reader.feed(dev.transport.read(65536, 0.25)):
                    answered = answered or (f.type == (P.STATS | P.REPLY) and f.seq == stats_seq)
            stats = None
            if answered:
                link.next_seq = (stats_seq + 1) & 0xFFFF
                stats = dev.stats()
    assert answered, (f"no STATS reply within 30 s after a burst of {len(burst)} bytes: "
                      "the link is stuck")
    assert stats is not None
