"""FAULT_RECORD (0x60, PROTOCOL.md "Fault record") in the host tool: the reply's decoder, the
names of CFSR's and HFSR's bits (fixel.fault), Device.fault_record against a scripted board
(host/tests/fakedevice.py), `fixel fault` and `fixel info` on it, and the simulator, which
has no fault record. test_qemu_fault.py reads a real record from the firmware under QEMU."""
from __future__ import annotations

import dataclasses
import json
import re
import struct
from pathlib import Path
from typing import Callable, Iterator, List, Optional, Tuple

import pytest

from fakedevice import FakeDevice, Reply, ResettingDevice, hello_info
from fixel import fault as F
from fixel import protocol as P
from fixel import transport
from fixel.api import Device
from fixel.cli import main
from fixel.errors import LinkIOError, UsageError, VerifyError

# what the lm3s6965evb firmware built with tests/emu/fault_probe.c records on the Cortex-M3
# (an undefined instruction in thread mode, escalated to HardFault): the shape of a real record
M3_RECORD = (1, 0x0000_0428, 0x0000_0445, 0x4100_0000, 0x0001_0000, 0x4000_0000)
WITH_FAULT = P.FEAT_DEPTH | P.FEAT_LIGHTING | P.FEAT_TEXTURE | P.FEAT_BANDS | P.FEAT_FAULT


class FaultyBoard(FakeDevice):
    """A board with a fault record (features bit 6): FAULT_RECORD answers `record` and, with
    flags bit 0, clears it afterwards, as board_app.c fault_request does. With features bit 7
    flags bit 1 adds streak and mode (a clear ends the streak, safe mode stays); without it
    the bit is refused with E_ARG, as the firmware before bit 1 did. A reserved bit is refused
    in the firmware's words: "bits 0 and 1 only" with bit 7, "bit 0 only" (the firmware
    before bit 1) without."""

    def __init__(self, record: Tuple[int, ...] = M3_RECORD, features: int = WITH_FAULT, streak: int = 0,
                 mode: int = 0) -> None:
        super().__init__(hello_info(features=features))
        self.record, self.streak, self.mode = record, streak, mode
        self.flags: List[int] = []
        self.answers = {P.FAULT_RECORD: self._fault}

    def _fault(self, f: P.Frame) -> Optional[Reply]:
        (flags,) = struct.unpack("<I", f.payload)
        self.flags.append(flags)
        known = P.FAULT_CLEAR | (P.FAULT_LONG if self.info.features & P.FEAT_FAULT_LONG else 0)
        if flags & ~known:
            self.error_count += 1
            only = "bits 0 and 1" if known & P.FAULT_LONG else "bit 0"
            return (P.ERROR, P.ErrorReply(P.E_ARG, f.type, f"FAULT_RECORD flags: {only} only").pack())
        reply = struct.pack("<6I", *self.record)
        if flags & P.FAULT_LONG:
            reply += struct.pack("<2I", self.streak, self.mode)
        if flags & 1:
            self.record, self.streak = (0,) * 6, 0
        return reply


# ------------------------------------------------------------------------------ decoding

def test_reply_decodes_field_by_field() -> None:
    rec = P.FaultRecord.unpack(struct.pack("<6I", 3, 0x0800_1234, 0xFFFF_FFF9, 0x2100_0003,
                                           0x0000_8200, 0x8000_0002))
    assert (rec.count, rec.pc, rec.lr, rec.xpsr, rec.cfsr, rec.hfsr) == (
        3, 0x0800_1234, 0xFFFF_FFF9, 0x2100_0003, 0x0000_8200, 0x8000_0002)
    assert rec.pack() == struct.pack("<6I", 3, 0x0800_1234, 0xFFFF_FFF9, 0x2100_0003,
                                     0x0000_8200, 0x8000_0002)
    assert P.type_name(P.FAULT_RECORD) == "FAULT_RECORD"
    assert P.type_name(P.FAULT_RECORD | P.REPLY) == "FAULT_RECORD_REPLY"


@pytest.mark.parametrize("size", [0, 20, 23, 25, 28])
def test_reply_of_another_size_refused(size: int) -> None:
    with pytest.raises(P.ProtocolError) as err:
        P.FaultRecord.unpack(bytes(size))
    assert err.value.code == P.E_LENGTH


def test_feature_bit_6_is_the_fault_record() -> None:
    assert P.FEAT_FAULT == 1 << 6 and P.FEATURE_NAMES[6] == "fault"
    assert [1 << i for i in range(7)] == [P.FEAT_DEPTH, P.FEAT_LIGHTING, P.FEAT_TEXTURE,
                                          P.FEAT_BANDS, P.FEAT_BOOT, P.FEAT_ANIM, P.FEAT_FAULT]


@pytest.mark.parametrize("cfsr,names", [
    (0, []),
    (0x0001_0000, ["UNDEFINSTR"]),                       # the probe's fault on the M3
    (0x0000_0082, ["DACCVIOL", "MMARVALID"]),            # a MemManage data access, address known
    (0x0000_8200, ["PRECISERR", "BFARVALID"]),           # a precise bus fault, address known
    (0x0000_0400, ["IMPRECISERR"]),
    (0x0000_1000, ["STKERR"]),
    (0x0202_0000, ["INVSTATE", "DIVBYZERO"]),
    (0x010C_0000, ["INVPC", "NOCP", "UNALIGNED"]),
    (0x0010_0004, ["bit 2", "bit 20"]),                  # reserved bits: named by number
])
def test_cfsr_bits_named(cfsr: int, names: List[str]) -> None:
    assert F.cfsr_names(cfsr) == names


@pytest.mark.parametrize("hfsr,names", [(0, []), (0x4000_0000, ["FORCED"]), (2, ["VECTTBL"]),
                                        (0x8000_0000, ["DEBUGEVT"]), (1, ["bit 0"])])
def test_hfsr_bits_named(hfsr: int, names: List[str]) -> None:
    assert F.hfsr_names(hfsr) == names


def test_describe_lines() -> None:
    lines = F.describe(P.FaultRecord(*M3_RECORD))
    assert lines == [
        "fault        1 since power-up or the last clear; the last:",
        "  pc         0x00000428",
        "  lr         0x00000445",
        "  xpsr       0x41000000",
        "  cfsr       0x00010000 UNDEFINSTR",
        "  hfsr       0x40000000 FORCED",
    ]
    m0 = F.describe(P.FaultRecord(1, 0x470, 0x48F, 0x6100_0000, 0, 0))  # the probe on the M0
    assert m0[4:] == ["  cfsr       0x00000000 (no bit set: ARMv6-M records 0)",
                      "  hfsr       0x00000000 (no bit set: ARMv6-M records 0)"]
    assert F.describe(P.FaultRecord()) == ["fault        none since power-up or the last clear"]


# ------------------------------------------------------------------------------ Device

def test_device_reads_and_clears_the_record() -> None:
    board = FaultyBoard()
    dev = Device(board)
    rec = dev.fault_record()
    assert rec == P.FaultRecord(*M3_RECORD)
    assert dev.fault_record(clear=True) == rec
    assert dev.fault_record() == P.FaultRecord()
    assert board.flags == [0, 0, P.FAULT_CLEAR, 0]  # clear=True reads first


def test_device_without_the_feature_refused() -> None:
    """No feature bit 6 (the simulator, a board built before it): FAULT_RECORD would be
    answered E_TYPE. It is a UsageError saying so, and nothing is sent."""
    board = FaultyBoard(features=P.FEAT_DEPTH | P.FEAT_BANDS)
    dev = Device(board)
    with pytest.raises(UsageError, match="fault_record: this device has no fault record"):
        dev.fault_record()
    assert [f.type for f in board.received] == [P.HELLO, P.NOP]  # what connect() sends


@pytest.mark.parametrize("answer,match", [
    (bytes(20), "FAULT_RECORD answered with a reply that does not decode"),
    (bytes(28), "FAULT_RECORD answered with a reply that does not decode"),
    ((P.STATS | P.REPLY, bytes(24)), "FAULT_RECORD was answered with STATS_REPLY"),
])
def test_reply_that_does_not_answer_refused(answer: object, match: str) -> None:
    board = FaultyBoard()
    board.answers = {P.FAULT_RECORD: answer}  # type: ignore[dict-item]
    with pytest.raises(VerifyError, match=match):
        Device(board).fault_record()


@pytest.mark.parametrize("clear", [2, -1, "yes", None])
def test_clear_is_a_flag(clear: object) -> None:
    board = FaultyBoard()
    with pytest.raises(UsageError, match="clear"):
        Device(board).fault_record(clear=clear)  # type: ignore[arg-type]
    assert board.flags == []


# ------------------------------------------------------------------------------ CLI

@pytest.fixture
def board(monkeypatch: pytest.MonkeyPatch) -> Iterator[Callable[..., FaultyBoard]]:
    """fake://: `--port fake://` opens the FaultyBoard the test made last."""
    made: List[FaultyBoard] = []

    def make(*args: object, **kwargs: object) -> FaultyBoard:
        made.append(FaultyBoard(*args, **kwargs))  # type: ignore[arg-type]
        return made[-1]
    monkeypatch.setitem(transport._REGISTRY, "fake", lambda url: made[-1])
    yield make


def test_cli_fault(board: Callable[..., FaultyBoard], capsys: pytest.CaptureFixture) -> None:
    fake = board()
    assert main(["fault", "--port", "fake://"]) == 0
    assert capsys.readouterr().out.splitlines() == F.describe(P.FaultRecord(*M3_RECORD))
    assert main(["fault", "--json", "--clear", "--port", "fake://"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out) == {"count": 1, "pc": 0x428, "lr": 0x445, "xpsr": 0x4100_0000,
                                   "cfsr": 0x1_0000, "cfsr_bits": ["UNDEFINSTR"],
                                   "hfsr": 0x4000_0000, "hfsr_bits": ["FORCED"]}
    assert "cleared" in out.err
    assert main(["fault", "--port", "fake://"]) == 0
    assert "none since power-up" in capsys.readouterr().out
    assert fake.flags == [0, 0, 1, 0]


def test_cli_fault_without_the_feature(board: Callable[..., FaultyBoard],
                                       capsys: pytest.CaptureFixture) -> None:
    board(features=P.FEAT_DEPTH)
    assert main(["fault", "--port", "fake://"]) == 2
    assert "this device has no fault record" in capsys.readouterr().err


def test_cli_info_shows_a_recorded_fault(board: Callable[..., FaultyBoard],
                                         capsys: pytest.CaptureFixture) -> None:
    fake = board()
    assert main(["info", "--port", "fake://"]) == 0
    out = capsys.readouterr().out
    assert "features     depth, lighting, texture, bands, fault" in out
    assert out.splitlines()[-6:] == F.describe(P.FaultRecord(*M3_RECORD))
    assert main(["info", "--json", "--port", "fake://"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["fault"]["cfsr_bits"] == ["UNDEFINSTR"] and info["fault"]["pc"] == 0x428
    assert fake.flags == [0, 0]  # info never clears


@pytest.mark.parametrize("features,record", [(WITH_FAULT, (0,) * 6), (P.FEAT_DEPTH, M3_RECORD)])
def test_cli_info_without_a_fault(board: Callable[..., FaultyBoard], capsys: pytest.CaptureFixture,
                                  features: int, record: Tuple[int, ...]) -> None:
    """count 0, or no feature bit 6 (and then no FAULT_RECORD asked): info as before."""
    fake = board(record, features)
    assert main(["info", "--port", "fake://"]) == 0
    assert "fault " not in capsys.readouterr().out
    assert main(["info", "--json", "--port", "fake://"]) == 0
    assert "fault" not in json.loads(capsys.readouterr().out)
    assert fake.flags == ([0, 0] if features & P.FEAT_FAULT else [])


# ------------------------------------------------------------------------------ simulator

def test_simulator_has_no_fault_record(capsys: pytest.CaptureFixture) -> None:
    from simserver import SimServer

    with SimServer(["--width", "32", "--height", "16"]) as sim:
        with Device.connect(sim.url) as dev:
            assert not dev.info.features & (P.FEAT_FAULT | P.FEAT_FAULT_LONG)
            with pytest.raises(UsageError, match="no fault record"):
                dev.fault_record()
            dev.sync()  # nothing was sent that the simulator refuses
            assert dev.stats()["errors_sent"] == 0
        assert main(["fault", "--port", sim.url]) == 2
        assert "no fault record" in capsys.readouterr().err
        assert main(["info", "--port", sim.url]) == 0
        assert "fault" not in capsys.readouterr().out


# ------------------------------------------------------------------------------ across a reset

class ClearThenResetBoard(ResettingDevice):
    """A board with a fault record that survives its resets (the top of RAM, startup.c). It
    applies a FAULT_RECORD with the clear flag, then resets before the reply goes out (a
    watchdog, a power dip): the host's retransmission meets the new session."""

    def __init__(self, record: Tuple[int, ...] = M3_RECORD, resets: int = 1) -> None:
        super().__init__(lambda f, applied: False)
        self.info = dataclasses.replace(self.info, features=WITH_FAULT)
        self.record = record
        self.resets = resets
        self.flags: List[int] = []
        self.answers[P.FAULT_RECORD] = self._fault

    def _fault(self, f: P.Frame) -> bytes:
        (flags,) = struct.unpack("<I", f.payload)
        self.flags.append(flags)
        reply = struct.pack("<6I", *self.record)
        if flags & 1:
            self.record = (0,) * 6
        return reply

    def write(self, data: bytes) -> None:
        for f in P.FrameReader().feed(bytes(data)):
            if (self.resets and f.type == P.FAULT_RECORD and f.session == self.session
                    and f.seq == self.rx_next and f.payload == struct.pack("<I", P.FAULT_CLEAR)):
                self.received.append(f)
                self._fault(f)  # applied: cleared, and the reply never leaves
                self.resets -= 1
                self.restart()
            else:
                super().write(f.encode())


def test_clear_whose_reply_a_reset_took_still_returns_the_record() -> None:
    """The clear applied, its reply lost to a device reset: the call, run again once the
    scene is restored, read the record the clear had emptied (count 0), and the fault was
    never seen. The record is read first, then cleared; after a reset, a record found empty
    was cleared by this call, and the one read is returned."""
    board = ClearThenResetBoard()
    dev = Device(board)
    rec = dev.fault_record(clear=True)
    assert rec == P.FaultRecord(*M3_RECORD)
    assert dev.resets_seen == 1
    assert dev.fault_record() == P.FaultRecord()


def test_clear_across_a_reset_of_a_new_fault_returns_the_new_one() -> None:
    """The clear applied, then the board faulted again (count 1, another pc) and reset: the
    record the caller gets is the newest, and it is the one cleared."""
    board = ClearThenResetBoard()
    newer = (1, 0x0000_0500, 0x0000_0501, 0x6100_0000, 0x0200_0000, 0x4000_0000)
    orig_restart = board.restart

    def restart_with_fault() -> None:
        orig_restart()
        board.record = newer
    board.restart = restart_with_fault  # type: ignore[method-assign]
    dev = Device(board)
    assert dev.fault_record(clear=True) == P.FaultRecord(*newer)
    assert dev.fault_record() == P.FaultRecord()


def test_clear_unconfirmed_at_a_timeout_names_the_record() -> None:
    """The clear applied, and the board answers no more: the LinkTimeout names the record
    read, which the caller would otherwise never see."""
    board = ClearThenResetBoard()
    dev = Device(board)
    dev.link.max_tries, dev.link.min_rto, dev.link.initial_rto = 2, 0.01, 0.02
    board.restart = lambda: setattr(board, "write", lambda data: None)  # type: ignore[method-assign]
    with pytest.raises(LinkIOError, match="the fault record read before it, which the device may "
                                          "have cleared: fault 1 since .* pc 0x00000428"):
        dev.fault_record(clear=True)


@pytest.mark.parametrize("answer,why", [
    ("refuse", "FAULT_RECORD refused"),
    (bytes(20), "does not decode"),
])
def test_cli_info_when_the_fault_record_fails(board: Callable[..., FaultyBoard],
                                              capsys: pytest.CaptureFixture, answer: object,
                                              why: str) -> None:
    """A board that announces bit 6 but refuses FAULT_RECORD (or answers it wrongly): info
    failed as a whole, printing nothing of what HELLO had said. It prints that, and says the
    fault record is unavailable and why."""
    fake = board()

    def refuse(f: P.Frame) -> Tuple[int, bytes]:
        fake.error_count += 1
        return (P.ERROR, P.ErrorReply(P.E_ARG, f.type, "FAULT_RECORD refused").pack())
    fake.answers = {P.FAULT_RECORD: refuse if answer == "refuse" else answer}  # type: ignore[dict-item]
    assert main(["info", "--port", "fake://"]) == 0
    out = capsys.readouterr().out
    assert "features     depth, lighting, texture, bands, fault" in out
    assert out.splitlines()[-1].startswith("fault        unavailable: ") and why in out.splitlines()[-1]
    assert main(["info", "--json", "--port", "fake://"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["width"] == 32 and why in info["fault_unavailable"]
    assert "fault" not in info


# ------------------------------------------------------------------------------ streak, safe mode

WITH_LONG = WITH_FAULT | P.FEAT_FAULT_LONG
SAFE_RECORD = (3,) + M3_RECORD[1:]  # tests/emu/fault_loop_probe.c: 3 faults in a row


def test_feature_bit_7_is_the_long_fault_record() -> None:
    assert P.FEAT_FAULT_LONG == 1 << 7 and P.FEATURE_NAMES[7] == "fault_streak"
    assert (P.FAULT_LONG, P.FAULT_MODE_SAFE) == (2, 1)


def test_long_reply_decodes_and_packs() -> None:
    words = SAFE_RECORD + (3, 1)
    rec = P.FaultRecord.unpack(struct.pack("<8I", *words))
    assert (rec.streak, rec.mode, rec.safe_mode) == (3, 1, True)
    assert rec.pack() == struct.pack("<8I", *words)
    short = P.FaultRecord.unpack(struct.pack("<6I", *SAFE_RECORD))
    assert (short.streak, short.mode, short.safe_mode) == (None, None, None)
    assert len(short.pack()) == 24
    with pytest.raises(P.ProtocolError, match="expected 32"):
        P.FaultRecord.unpack(bytes(24), long=True)
    with pytest.raises(P.ProtocolError, match="expected 24"):
        P.FaultRecord.unpack(bytes(32), long=False)


def test_device_asks_the_long_reply_of_a_board_announcing_bit_7() -> None:
    """A board in safe mode (3 faults in a row): the host asked only for the short reply and
    could not tell. With bit 7 it asks for the long one, and the record says so."""
    board = FaultyBoard(SAFE_RECORD, WITH_LONG, streak=3, mode=P.FAULT_MODE_SAFE)
    dev = Device(board)
    rec = dev.fault_record()
    assert rec == P.FaultRecord(*SAFE_RECORD, streak=3, mode=1) and rec.safe_mode is True
    assert dev.fault_record(clear=True) == rec
    after = dev.fault_record()  # cleared: safe mode lasts until the next reset
    assert (after.count, after.streak, after.safe_mode) == (0, 0, True)
    assert board.flags == [P.FAULT_LONG, P.FAULT_LONG, P.FAULT_LONG | P.FAULT_CLEAR, P.FAULT_LONG]
    assert board.error_count == 0


def test_device_never_sends_bit_1_to_a_board_without_bit_7() -> None:
    """Firmware before bit 7 refuses flags bit 1 with E_ARG: it is asked the short reply."""
    board = FaultyBoard(features=WITH_FAULT, streak=3, mode=1)
    dev = Device(board)
    rec = dev.fault_record()
    assert (rec.streak, rec.mode, rec.safe_mode) == (None, None, None)
    dev.fault_record(clear=True)
    assert board.flags == [0, 0, P.FAULT_CLEAR] and board.error_count == 0


def test_reserved_flags_refused_in_the_firmware_words() -> None:
    """The fake board refuses a reserved flags bit with the message board_app.c
    fault_request gives (read from it, so the two cannot drift apart)."""
    source = (Path(__file__).resolve().parents[2] / "firmware" / "boards" / "common"
              / "board_app.c").read_text()
    said = re.findall(r'"(FAULT_RECORD flags: [^"]*)"', source)
    assert len(said) == 1, said
    answer = FaultyBoard(features=WITH_LONG)._fault(P.Frame(P.FAULT_RECORD, struct.pack("<I", 4)))
    assert isinstance(answer, tuple) and answer[0] == P.ERROR
    err = P.ErrorReply.unpack(answer[1])
    assert (err.code, err.message) == (P.E_ARG, said[0])


def test_short_reply_to_the_long_request_refused() -> None:
    board = FaultyBoard(features=WITH_LONG)
    board.answers = {P.FAULT_RECORD: struct.pack("<6I", *M3_RECORD)}
    with pytest.raises(VerifyError, match="does not decode.*expected 32"):
        Device(board).fault_record()


def test_describe_streak_and_mode() -> None:
    safe = F.describe(P.FaultRecord(*SAFE_RECORD, streak=3, mode=1))
    assert safe[:6] == F.describe(P.FaultRecord(*SAFE_RECORD))
    assert safe[6] == "  streak     3 in a row (a start that served a host ends it)"
    assert safe[7].startswith("  mode       SAFE MODE: ") and "without its panel" in safe[7]
    assert F.describe(P.FaultRecord(*M3_RECORD, streak=0, mode=0))[6:] == [
        "  streak     0 in a row (a start that served a host ends it)", "  mode       normal"]
    cleared = F.describe(P.FaultRecord(streak=0, mode=1))
    assert cleared[0] == "fault        none since power-up or the last clear"
    assert cleared[2].startswith("  mode       SAFE MODE: ")
    js = F.to_json(P.FaultRecord(*SAFE_RECORD, streak=3, mode=1))
    assert (js["streak"], js["mode"], js["safe_mode"]) == (3, 1, True)
    assert not {"streak", "mode", "safe_mode"} & set(F.to_json(P.FaultRecord(*M3_RECORD)))


def test_cli_fault_says_safe_mode(board: Callable[..., FaultyBoard],
                                  capsys: pytest.CaptureFixture) -> None:
    fake = board(SAFE_RECORD, WITH_LONG, 3, 1)
    assert main(["fault", "--port", "fake://"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == F.describe(P.FaultRecord(*SAFE_RECORD, streak=3, mode=1))
    assert any(line.startswith("  mode       SAFE MODE") for line in out)
    assert main(["fault", "--json", "--clear", "--port", "fake://"]) == 0
    res = capsys.readouterr()
    js = json.loads(res.out)
    assert (js["count"], js["streak"], js["mode"], js["safe_mode"]) == (3, 3, 1, True)
    assert "cleared; the board stays in safe mode until it resets" in res.err
    assert fake.flags == [2, 2, 3]


def test_cli_info_says_safe_mode_even_with_the_record_cleared(
        board: Callable[..., FaultyBoard], capsys: pytest.CaptureFixture) -> None:
    """count 0 hid the record from `fixel info`; in safe mode the record shows anyway."""
    board((0,) * 6, WITH_LONG, 0, 1)
    assert main(["info", "--port", "fake://"]) == 0
    out = capsys.readouterr().out
    assert "features     depth, lighting, texture, bands, fault, fault_streak" in out
    assert out.splitlines()[-3:] == F.describe(P.FaultRecord(streak=0, mode=1))
    assert main(["info", "--json", "--port", "fake://"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["safe_mode"] is True and info["fault"]["safe_mode"] is True


@pytest.mark.parametrize("features,safe", [(WITH_LONG, False), (WITH_FAULT, None)])
def test_cli_info_json_safe_mode_key(board: Callable[..., FaultyBoard],
                                     capsys: pytest.CaptureFixture, features: int,
                                     safe: object) -> None:
    """A normal start: info as before, with "safe_mode": false; no bit 7: no key."""
    board((0,) * 6, features)
    assert main(["info", "--port", "fake://"]) == 0
    assert "fault " not in capsys.readouterr().out
    assert main(["info", "--json", "--port", "fake://"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert "fault" not in info and info.get("safe_mode", None) is safe
