"""End to end on QEMU's lm3s6965evb: the firmware (Cortex-M3 build, and the Cortex-M0 build
with -cpu cortex-m0) runs the device loop; the host tool streams a scene over the UART
(a TCP chardev) and the OLED is captured with QMP screendump. The emulated panel must equal
the simulator's GRAY4 render of the same scene, pixel for pixel."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, Iterator, Tuple

import numpy as np
import pytest

from conftest import BUILD, REPO, require, require_tool

if TYPE_CHECKING:
    from qemu import Board

sys.path.insert(0, str(REPO / "tests" / "emu"))

BUILDS = {
    "m3": (BUILD / "arm" / "m3-os" / "boards" / "lm3s6965evb.elf", None),
    "m0": (BUILD / "arm" / "m0-os" / "boards" / "lm3s6965evb.elf", "cortex-m0"),
}
SIM = Path(os.environ.get("FIXEL_SIM", BUILD / "o2" / "fixel-sim"))
W, H = 128, 64
# The host's retransmission timeout while stage times are measured. A retransmission's bytes
# reach the device while it renders, and its UART RX interrupt runs inside the timed stages
# (a loaded machine delayed QEMU past the usual timeout of 0.25 s and added 9 to 42 ticks to a
# stage). The TCP chardev loses nothing, so here every retransmission is such a false alarm.
QUIET_RTO = 10.0


def _board(which: str, icount: bool = False) -> Board:
    require_tool("qemu-system-arm")
    elf, cpu = BUILDS[which]
    require(elf.exists(), f"{elf} not built (make fw needs arm-none-eabi-gcc)")
    from qemu import Board
    return Board(str(elf), machine="lm3s6965evb", cpu=cpu, icount=icount)


def panel_levels(ppm: Path) -> np.ndarray:
    """The SSD0323's 128x64 gray levels (0..15) from QEMU's 512x256 screendump, after
    checking that every 4x4 block is one gray n * 17."""
    from qemu import read_ppm
    w, h, px = read_ppm(str(ppm))
    assert (w, h) == (4 * W, 4 * H)
    img = np.frombuffer(px, dtype=np.uint8).reshape(h, w, 3).astype(np.int32)
    assert np.all(img[:, :, 0] == img[:, :, 1]) and np.all(img[:, :, 1] == img[:, :, 2])
    blocks = img[:, :, 0].reshape(H, 4, W, 4)
    assert np.all(blocks == blocks[:, :1, :, :1]), "a magnified pixel is not uniform"
    gray = blocks[:, 0, :, 0]
    assert np.all(gray % 17 == 0)
    return gray // 17


def rgb_levels(rgb: np.ndarray) -> np.ndarray:
    """READBACK of a GRAY4 panel: r = g = b = n * 17."""
    a: np.ndarray = rgb.astype(np.int32)
    assert np.all(a[:, :, 0] == a[:, :, 1]) and np.all(a[:, :, 1] == a[:, :, 2])
    assert np.all(a[:, :, 0] % 17 == 0)
    return a[:, :, 0] // 17


@pytest.fixture(scope="module")
def sim_levels() -> np.ndarray:
    """The simulator's GRAY4 render of the test scene (128x64, 8-row bands, as the board)."""
    require(SIM.exists(), f"{SIM} not built")
    from fixel.api import Device
    from scenes import stream_test_scene
    with Device.connect(f"sim://?width={W}&height={H}&format=gray4&band_rows=8") as dev:
        stream_test_scene(dev, W / H)
        return rgb_levels(dev.readback())


def _run_scene(which: str, tmp_path: Path, icount: bool = False,
               readback: bool = True) -> Tuple[np.ndarray, np.ndarray, Dict[str, Any], str]:
    from fixel.api import Device
    from scenes import stream_test_scene
    with _board(which, icount=icount) as board:
        with Device.connect(board.url, connect_timeout=20) as dev:
            assert (dev.width, dev.height, dev.info.pixel_format) == (W, H, 4)
            if icount:
                dev.link.min_rto = dev.link.initial_rto = QUIET_RTO
            stream_test_scene(dev, W / H)
            if icount:
                assert dev.link.stats.retransmits == 0, "the host sent frames again: stages timed its bytes"
            shot = tmp_path / f"{which}.ppm"
            board.screendump(str(shot))
            panel = panel_levels(shot)
            stats = dev.stats()
            back = rgb_levels(dev.readback()) if readback else panel
            hz = dev.info.clock_hz
        # `fixel stats` on the same board, as a user would run it.
        cli = subprocess.run([sys.executable, "-m", "fixel", "stats", "--port", board.url, "--json"],
                             capture_output=True, text=True, timeout=60, cwd=REPO / "host")
        assert cli.returncode == 0, cli.stderr
        cli_stats = json.loads(cli.stdout)
        assert cli_stats["clock_hz"] == hz == 12_500_000
        for stage in ("t_transform", "t_setup", "t_raster", "t_flush"):
            assert cli_stats[stage] >= stats[stage] > 0, stage
    return panel, back, stats, json.dumps(cli_stats)


@pytest.mark.parametrize("which", ["m3", "m0"])
def test_panel_equals_simulator(which: str, tmp_path: Path, sim_levels: np.ndarray) -> None:
    panel, readback, stats, _ = _run_scene(which, tmp_path)
    # The scene drew something with several gray levels, not an empty or flat panel.
    assert stats["frames"] == 1 and stats["tris_drawn"] > 0
    assert len(np.unique(panel)) >= 6
    diff = panel != sim_levels
    assert not diff.any(), (f"{int(diff.sum())} pixels differ from the simulator, first at "
                            f"{tuple(int(v) for v in np.argwhere(diff)[0])}")
    # READBACK re-renders on the device: it shows what the panel shows.
    assert np.array_equal(readback, panel)


def test_stage_times_are_instruction_counts(tmp_path: Path) -> None:
    """With -icount shift=0 SysTick advances once per 80 instructions (12.5 MHz), so a stage
    time in STATS is that stage's instruction count in units of 80. A stage is timed over
    several intervals (one per band: 8 here), each read to within the tick that the
    counter's phase decides, so two boots rendering the same frame agree to 8 ticks. The
    host's timing (when bytes arrive) does not enter as long as no bytes arrive during the
    frame: the UART RX interrupt's instructions count in whatever stage they interrupt, so
    the host must not send anything again (QUIET_RTO), and both boots received the same bytes."""
    runs = [_run_scene("m3", tmp_path, icount=True, readback=False)[2] for _ in range(2)]
    assert runs[0]["rx_bytes"] == runs[1]["rx_bytes"], "the boots did not receive the same bytes"
    stages = ("t_transform", "t_setup", "t_raster", "t_flush")
    for s in stages:
        assert runs[0][s] > 10, f"{s} not measured: {runs[0][s]}"
        assert abs(runs[0][s] - runs[1][s]) <= H // 8, f"{s}: {runs[0][s]} then {runs[1][s]} ticks"
    # The frame's stages add up to less than the whole session ran (sanity of the unit).
    assert sum(runs[0][s] for s in stages) * 80 < 50_000_000
