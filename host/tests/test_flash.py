"""`fixel flash` end to end against the simulator's bootloader and its file-backed flash,
including power loss: the simulator is killed at random points of an upload (between
requests, and inside a flash erase or program), the old image must still be the bootable one
after every restart, and the upload must resume and finish."""
from __future__ import annotations

import dataclasses
import os
import random
import signal
import struct
from pathlib import Path
from typing import Callable, Dict, List, Optional, Tuple

import pytest

from conftest import require
from fakedevice import ResettingDevice
from fixel import flash as F
from fixel import protocol as P
from fixel.errors import EXIT_VERIFY, FixelError, LinkIOError
from fixel.link import DeviceReset
from fixel.transport.serial import SerialTransport
from fixel.transport.sim import SimProcess, sim_binary


def _image(seed: int, n: int) -> bytes:
    return random.Random(seed).randbytes(n)


class Board:
    """A simulator process with a flash file; restartable, like power cycling a board."""

    def __init__(self, flash_file: Path, cut_after: Optional[int] = None) -> None:
        env_key = "FIXEL_SIM_FLASH_CUT"
        old = os.environ.get(env_key)
        if cut_after is not None:
            os.environ[env_key] = str(cut_after)
        try:
            self.sim = SimProcess({"flash": str(flash_file)})
        finally:
            if cut_after is not None:
                if old is None:
                    os.environ.pop(env_key, None)
                else:
                    os.environ[env_key] = old
        self.t = SerialTransport(self.sim.path, exclusive=False)
        self.link = F.BootLink(self.t, timeout=2.0)
        self.link.hello()

    def kill(self) -> None:
        if self.sim.alive():
            self.sim.signal(signal.SIGKILL)
        self.sim.proc.wait(timeout=5)

    def close(self) -> None:
        try:
            self.t.close()
        finally:
            self.sim.stop()


@pytest.fixture
def sim_ready() -> None:
    require(sim_binary().exists(), f"simulator not built: {sim_binary()}")


@pytest.fixture
def flash_file(tmp_path: Path) -> Path:
    return tmp_path / "flash.bin"


def test_fresh_flash_then_update_survives_restart(sim_ready: None, flash_file: Path) -> None:
    a, b = _image(1, 23_456), _image(2, 30_001)
    board = Board(flash_file)
    try:
        st = F.status(board.link)
        assert not st.has_active and not st.has_session
        assert st.page_size == 1024 and st.slot_size >= len(b)
        seen: List[int] = []
        res = F.flash_image(board.link, a, progress=seen.append)
        assert res.resumed_from == 0 and sum(seen) == len(a)
        assert res.status.active_is(a) and res.status.active_seq == 1
    finally:
        board.close()
    board = Board(flash_file)  # power cycle: the image is still there
    try:
        st = F.status(board.link)
        assert st.active_is(a) and not st.active_is(b)
        session = board.link.link.session
        res = F.flash_image(board.link, b, hash_name="crc32", reboot=True)
        assert res.status.active_is(b) and res.status.active_seq == 2
        assert res.status.active_slot != st.active_slot
        board.link.hello()  # REBOOT: the device comes back with a new session
        assert board.link.link.session != session
        assert F.status(board.link).active_is(b)
    finally:
        board.close()
    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(b)
    finally:
        board.close()


def test_power_loss_during_upload_keeps_old_image_and_resumes(sim_ready: None, flash_file: Path) -> None:
    old, new = _image(3, 20_000), _image(4, 41_000)
    board = Board(flash_file)
    try:
        F.flash_image(board.link, old)
    finally:
        board.close()

    rng = random.Random(1234)
    resumed_offsets = []
    kills = 0
    # 3 cuts inside a flash erase or program (the n-th since the simulator started; an
    # upload of 41 pages takes about 125), then 4 kills between requests at random offsets
    plan = [("cut", rng.randrange(3, 40)) for _ in range(3)]
    plan += [("kill", rng.randrange(1, len(new))) for _ in range(4)]
    for how, where in plan:
        board = Board(flash_file, cut_after=where if how == "cut" else None)
        try:
            st = F.status(board.link)
            assert st.active_is(old), f"after {kills} power cuts the old image must boot"

            def killer(n: int, _state: Dict[str, int] = {"done": 0}) -> None:
                _state["done"] += n
                if how == "kill" and _state["done"] >= where:
                    board.kill()

            with pytest.raises((LinkIOError, OSError)):
                F.flash_image(board.link, new, progress=killer)
            kills += 1
        finally:
            board.close()
        board = Board(flash_file)
        try:
            st = F.status(board.link)
            assert st.active_is(old), f"{how} at {where}: the old image no longer boots"
            if st.has_session:
                assert st.next_offset % st.page_size == 0 or st.next_offset == len(new)
                resumed_offsets.append(st.next_offset)
        finally:
            board.close()
    assert kills == len(plan)
    assert any(o > 0 for o in resumed_offsets), "no cut ever left a resumable upload"

    board = Board(flash_file)
    try:
        before = F.status(board.link)
        res = F.flash_image(board.link, new)
        assert res.resumed_from == before.next_offset
        assert res.resumed_from > 0
        assert res.bytes_sent == len(new) - res.resumed_from
        assert res.status.active_is(new)
    finally:
        board.close()
    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(new)
    finally:
        board.close()


def _reboot(board: Board) -> None:
    board.link.request(F.REBOOT, struct.pack("<I", 0), want_reply=False)
    board.link.hello()


def test_flash_unreadable_at_a_reset_refuses_uploads(sim_ready: None, flash_file: Path) -> None:
    """The flash file cannot be read when the simulator re-reads it at a REBOOT: the failure
    was ignored, the device reported no bootable image and took the next upload into slot A,
    which holds the bootable image. Now IMAGE_STATUS says so (fault), IMAGE_BEGIN is refused,
    nothing is written, and a later reset that reads the flash finds the image again."""
    a, b = _image(11, 5_000), _image(12, 6_000)
    board = Board(flash_file)
    try:
        F.flash_image(board.link, a)
        saved = flash_file.read_bytes()
        os.truncate(flash_file, 0)  # every read now fails
        _reboot(board)
        st = F.status(board.link)
        assert st.fault and not st.has_active
        with pytest.raises(F.BootError, match="could not read its flash") as err:
            F.flash_image(board.link, b)
        assert err.value.status == F.ST_EFLASH
        begin = struct.pack("<IIB3x", len(b), st.board_id, F.HASH_CRC32) + F.image_hash(b, F.HASH_CRC32)
        code, _ = F._result("BEGIN", board.link.request(F.IMAGE_BEGIN, begin))
        assert code == F.ST_EFLASH
        assert flash_file.stat().st_size == 0, "the device wrote to a flash it could not read"
        with open(flash_file, "r+b") as f:  # the same file the simulator has open
            f.write(saved)
        _reboot(board)
        st = F.status(board.link)
        assert not st.fault and st.active_is(a) and st.active_slot == 0
        assert F.flash_image(board.link, b).status.active_slot == 1
    finally:
        board.close()


def test_image_for_another_board_is_bad_input(sim_ready: None, flash_file: Path) -> None:
    """IMAGE_BEGIN refused with "image built for another board" exited 4 (I/O), where the
    host's own refusal of an image too large for the slot exits 2: both are bad input."""
    from fixel.errors import EXIT_IO, EXIT_USAGE, exit_code_for

    board = Board(flash_file)
    try:
        with pytest.raises(F.BootError, match="image built for another board") as err:
            F.flash_image(board.link, _image(13, 3_000), board_id=0x12345678)
        assert exit_code_for(err.value) == EXIT_USAGE
        assert not F.status(board.link).has_session
    finally:
        board.close()
    assert exit_code_for(F.BootError("IMAGE_BEGIN", 3)) == EXIT_USAGE  # image too large
    assert exit_code_for(F.BootError("IMAGE_WRITE at 0", 6)) == EXIT_IO  # misaligned write
    assert exit_code_for(F.BootError("IMAGE_BEGIN", F.ST_EFLASH)) == EXIT_IO


def test_device_rejects_image_whose_hash_does_not_match(sim_ready: None, flash_file: Path) -> None:
    good, bad = _image(5, 9_000), _image(6, 9_000)
    board = Board(flash_file)
    try:
        F.flash_image(board.link, good)
        link = board.link
        import struct
        begin = struct.pack("<IIB3x", len(bad), F.status(link).board_id, F.HASH_SHA256)
        begin += F.image_hash(good[:-1] + b"\x00", F.HASH_SHA256)  # promises other bytes
        code, nxt = F._result("BEGIN", link.request(F.IMAGE_BEGIN, begin))
        assert code == 0 and nxt == 0
        off = 0
        while off < len(bad):
            code, off = F._result("WRITE", link.request(F.IMAGE_WRITE, struct.pack("<I", off) + bad[off:off + 512]))
            assert code == 0
        code, _ = F._result("VERIFY", link.request(F.IMAGE_VERIFY))
        assert code == F.ST_EVERIFY
        code, _ = F._result("COMMIT", link.request(F.IMAGE_COMMIT))
        assert code != 0
        assert F.status(link).active_is(good)
    finally:
        board.close()


def test_cli_flash_progress_and_exit_code_5(sim_ready: None, flash_file: Path, tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch,
                                            capfd: pytest.CaptureFixture[str]) -> None:
    from fixel.cli import main

    fw = tmp_path / "fw.bin"
    image = _image(7, 12_345)
    fw.write_bytes(image)
    url = f"sim://?flash={flash_file}"
    monkeypatch.setenv("FIXEL_PROGRESS", "1")
    assert main(["flash", str(fw), "--port", url]) == 0
    err = capfd.readouterr().err
    assert "flash" in err and "12.1k/12.1k" in err  # the tqdm bar reached the end

    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(image)
    finally:
        board.close()

    # The host's hash disagrees with the bytes sent: the device's verify fails -> exit 5.
    other = _image(8, 5_000)
    fw.write_bytes(other)
    real = F.image_hash
    monkeypatch.setattr(F, "image_hash", lambda data, t: real(data + b"!", t))
    assert main(["flash", str(fw), "--port", url, "--hash", "crc32", "--no-reboot"]) == EXIT_VERIFY
    monkeypatch.setattr(F, "image_hash", real)
    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(image), "a failed verify must leave the old image"
    finally:
        board.close()


def test_cli_refuses_device_without_bootloader_and_oversized_image(
        sim_ready: None, flash_file: Path, tmp_path: Path,
        capfd: pytest.CaptureFixture[str]) -> None:
    from fixel.cli import main
    from fixel.errors import EXIT_USAGE

    fw = tmp_path / "fw.bin"
    fw.write_bytes(_image(9, 1000))
    # a simulator started without --flash has no bootloader: HELLO_INFO says so
    assert main(["flash", str(fw), "--port", "sim://", "--quiet"]) == EXIT_USAGE
    assert "has no bootloader" in capfd.readouterr().err
    # an image larger than a slot is refused before anything is written
    fw.write_bytes(_image(10, 200_000))
    assert main(["flash", str(fw), "--port", f"sim://?flash={flash_file}", "--quiet"]) == EXIT_USAGE
    assert "does not fit" in capfd.readouterr().err
    board = Board(flash_file)
    try:
        st = F.status(board.link)
        assert not st.has_active and not st.has_session
    finally:
        board.close()


def test_cli_flash_carries_on_after_a_device_reset(sim_ready: None, flash_file: Path,
                                                   tmp_path: Path,
                                                   capfd: pytest.CaptureFixture[str]) -> None:
    from fixel.cli import main

    fw = tmp_path / "fw.bin"
    image = _image(11, 41_000)
    fw.write_bytes(image)
    # the simulated board resets itself once, 20 frames into the upload (a brown-out)
    url = f"sim://?flash={flash_file}&reset-after=20"
    assert main(["flash", str(fw), "--port", url, "--no-reboot"]) == 0
    err = capfd.readouterr().err
    assert "resumed at" in err and "resumed at 0" not in err
    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(image)
    finally:
        board.close()


def test_cli_flash_survives_a_reset_while_connecting(sim_ready: None, flash_file: Path,
                                                    tmp_path: Path) -> None:
    """The board resets right after answering the first HELLO, before the NOP that opens the
    connection: `fixel flash` failed (exit code 4) with a bare "device reset" before sending
    anything. Now it says HELLO again and flashes."""
    from fixel.cli import main

    fw = tmp_path / "fw.bin"
    image = _image(17, 5000)
    fw.write_bytes(image)
    assert main(["flash", str(fw), "--port", f"sim://?flash={flash_file}&reset-after=1", "--no-reboot"]) == 0
    board = Board(flash_file)
    try:
        assert F.status(board.link).active_is(image)
    finally:
        board.close()


def test_first_hello_to_a_device_that_keeps_resetting_fails_clearly() -> None:
    with pytest.raises(LinkIOError, match=r"reset 3 times while it was being connected to") as err:
        F.first_hello(F.BootLink(ResettingBoot(lambda f, applied: f.type == P.NOP)))
    assert not isinstance(err.value, DeviceReset)


def test_flash_over_a_noisy_link(sim_ready: None, flash_file: Path) -> None:
    """Bit flips on the way in and lost frames on the way out: the link retransmits, the device
    answers a repeated IMAGE_WRITE from its cached reply without writing twice, and the
    image still verifies on the device."""
    image = _image(12, 12_000)
    sim = SimProcess({"flash": str(flash_file), "flip-every": "4001", "drop-every": "10"})
    t = SerialTransport(sim.path, exclusive=False)
    try:
        link = F.BootLink(t, timeout=2.0)
        link.hello()
        res = F.flash_image(link, image)
        assert res.status.active_is(image)
        assert link.link.stats.retransmits > 0
    finally:
        t.close()
        sim.stop()


class ScriptedBoot:
    """A bootloader that answers IMAGE_STATUS and IMAGE_BEGIN properly and every IMAGE_WRITE
    with answer(offset, length) -> (status, next offset); at most 200 writes."""

    max_payload = 1024

    def __init__(self, answer: Callable[[int, int], Tuple[int, int]], begin_next: int = 0) -> None:
        self.answer, self.begin_next, self.writes = answer, begin_next, 0

    def request(self, typ: int, payload: bytes = b"", **kw: object) -> bytes:
        import struct

        if typ == F.IMAGE_STATUS:
            return struct.pack("<BBBB7I", 0, 0, 0, 0, 1, 1 << 20, 0, 0, 0, 0, 1024).ljust(96, b"\0")
        if typ == F.IMAGE_BEGIN:
            return struct.pack("<B3xI", F.ST_OK, self.begin_next)
        assert typ == F.IMAGE_WRITE
        self.writes += 1
        assert self.writes <= 200, "the host keeps writing: it would never stop"
        (off,) = struct.unpack_from("<I", payload)
        code, nxt = self.answer(off, len(payload) - 4)
        return struct.pack("<B3xI", code, nxt)


@pytest.mark.parametrize("answer, begin_next, message", [
    (lambda off, n: (F.ST_OK, off), 0, r"IMAGE_WRITE at 0: .* answered next offset 0, not 1016"),
    (lambda off, n: (F.ST_OK, off + 2 * n), 0, r"answered next offset 2032, not 1016"),
    (lambda off, n: (F.ST_EOFFSET, 1016 if off == 0 else 0), 0, r"IMAGE_WRITE at 1016: not the next offset"),
    (lambda off, n: (F.ST_EOFFSET, off), 0, r"IMAGE_WRITE at 0: not the next offset"),
    (lambda off, n: (F.ST_OK, off + n), 9000, r"IMAGE_BEGIN: the device resumes at offset 9000, past"),
    (lambda off, n: (F.ST_EOFFSET, 0) if off == 1016 else (F.ST_OK, off + n), 0,
     r"IMAGE_WRITE at 1016: the device went back to offset 0 a second time"),
], ids=["no-progress", "skips-ahead", "offset-ping-pong", "offset-is-its-own", "resume-past-end",
        "keeps-going-back"])
def test_inconsistent_write_replies_end_the_upload(answer: Callable[[int, int], Tuple[int, int]],
                                                   begin_next: int, message: str) -> None:
    """A device whose IMAGE_WRITE answers contradict themselves kept the host writing the
    same chunk forever (no progress, or two offsets sent back and forth, or taking a chunk
    and then asking for the one before it again: each round erased and wrote the same flash
    pages again), or had it skip data it never sent."""
    link = ScriptedBoot(answer, begin_next)
    with pytest.raises(FixelError, match=message):
        F.flash_image(link, _image(5, 4000))  # type: ignore[arg-type]


class ResettingBoot(ResettingDevice):
    """A bootloader over the link (IMAGE_STATUS, IMAGE_BEGIN, IMAGE_WRITE, IMAGE_VERIFY,
    IMAGE_COMMIT, REBOOT) that resets when reset(frame, applied) says, as ResettingDevice
    does; what it wrote is in flash and survives the reset, so IMAGE_BEGIN of the same image
    resumes at the next offset."""

    def __init__(self, reset: Callable[[P.Frame, List[P.Frame]], bool]) -> None:
        super().__init__(reset)
        self.info = dataclasses.replace(self.info, features=self.info.features | P.FEAT_BOOT)
        self.written = bytearray()
        self.begun: Optional[bytes] = None  # the IMAGE_BEGIN payload of the upload in flash
        self.active: Optional[bytes] = None
        self.writes = self.commits = 0  # applied
        self.answers = {F.IMAGE_STATUS: lambda f: self._status(), F.IMAGE_BEGIN: self._begin,
                        F.IMAGE_WRITE: self._write, F.IMAGE_VERIFY: lambda f: self._result(F.ST_OK),
                        F.IMAGE_COMMIT: self._commit}

    def _result(self, code: int, nxt: int = 0) -> bytes:
        return struct.pack("<B3xI", code, nxt)

    def _status(self) -> bytes:
        act = self.active or b""
        head = struct.pack("<BBBB7I", F.F_ACTIVE if act else 0, 0, F.HASH_SHA256, F.HASH_SHA256,
                           1, 1 << 20, 1, len(act), len(self.written), 0, 1024)
        return head.ljust(32, b"\0") + F.image_hash(act, F.HASH_SHA256) + bytes(32)

    def _begin(self, f: P.Frame) -> bytes:
        if f.payload != self.begun:
            self.begun, self.written = f.payload, bytearray()
        return self._result(F.ST_OK, len(self.written))

    def _write(self, f: P.Frame) -> bytes:
        (off,) = struct.unpack_from("<I", f.payload)
        if off != len(self.written):
            return self._result(F.ST_EOFFSET, len(self.written))
        self.written += f.payload[4:]
        self.writes += 1
        return self._result(F.ST_OK, len(self.written))

    def _commit(self, f: P.Frame) -> bytes:
        self.active, self.begun = bytes(self.written), None
        self.commits += 1
        return self._result(F.ST_OK)


def _count(frames: List[P.Frame], typ: int) -> int:
    return sum(1 for f in frames if f.type == typ)


def test_reset_while_saying_hello_again_is_survived() -> None:
    """A reset mid-upload, and another while flash_resuming says HELLO again (at the NOP that
    opens the new connection): the second escaped from the except clause as a bare
    DeviceReset. Now it counts as one of the resets, and the upload resumes and commits."""
    image = _image(13, 5000)
    resets = [0]

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        hit = ((resets[0] == 0 and f.type == F.IMAGE_WRITE and _count(applied, F.IMAGE_WRITE) == 2)
               or (resets[0] == 1 and f.type == P.NOP))
        resets[0] += hit
        return hit
    fake = ResettingBoot(reset)
    link = F.BootLink(fake)
    res = F.flash_resuming(link, image)
    assert resets[0] == 2 and res.resumed_from > 0
    assert fake.active == image and res.status.active_is(image)


def test_device_that_keeps_resetting_fails_clearly_naming_the_stage() -> None:
    """A device that resets at the second IMAGE_WRITE of every session: after the last retry
    flash_resuming re-raised the bare DeviceReset. Now one count bounds the resets of the
    whole call, and the error says how many there were and what the last interrupted."""
    fake = ResettingBoot(lambda f, applied: f.type == F.IMAGE_WRITE and _count(applied, F.IMAGE_WRITE) == 1)
    link = F.BootLink(fake)
    with pytest.raises(LinkIOError, match=r"reset 4 times during one flash, the last during "
                                          r"IMAGE_WRITE at offset \d+; giving up") as err:
        F.flash_resuming(link, _image(14, 20_000))
    assert not isinstance(err.value, DeviceReset)


def test_reset_after_the_commit_does_not_flash_the_image_again() -> None:
    """A reset just after the IMAGE_COMMIT took (at the IMAGE_STATUS that checks it): the
    upload ran again from IMAGE_BEGIN, a second copy written over the slot that held the old
    image, and committed again. Now the device's report that this image is bootable ends it."""
    image = _image(15, 5000)
    fired = [False]
    fake: ResettingBoot

    def reset(f: P.Frame, applied: List[P.Frame]) -> bool:
        hit = f.type == F.IMAGE_STATUS and fake.active == image and not fired[0]
        fired[0] |= hit
        return hit
    fake = ResettingBoot(reset)
    res = F.flash_resuming(F.BootLink(fake), image)
    assert fired[0] and fake.active == image and res.status.active_is(image)
    assert fake.commits == 1 and fake.writes == -(-len(image) // 1016)


def test_reset_at_reboot_is_the_reboot() -> None:
    """REBOOT resets the board after its ACK; with that ACK lost on the way the host met the
    reset, and flash_resuming uploaded and committed the image again (and asked to reboot
    again, meeting the same reset, until it gave up). Now it is the
    reboot asked for."""
    image = _image(16, 5000)
    fake = ResettingBoot(lambda f, applied: f.type == F.REBOOT)
    res = F.flash_resuming(F.BootLink(fake), image, reboot=True)
    assert res.status.active_is(image) and fake.commits == 1
    assert sum(1 for f in fake.received if f.type == F.REBOOT) == 1


def _status_reply(flags: int, active_type: int, session_type: int) -> bytes:
    head = struct.pack("<BBBB7I", flags, 0, active_type, session_type, 1, 1 << 20, 3, 100, 100,
                       100, 1024)
    return head + bytes(range(32)) + bytes(range(64, 96))


def test_status_with_an_unknown_hash_type_is_refused() -> None:
    """IMAGE_STATUS with a hash type this host does not know was read as a 4-byte hash (the
    image then taken for another, or image_hash's "unknown hash type" as bad input, exit 2)."""
    for flags, aht, sht in [(F.F_ACTIVE, 3, 0), (F.F_SESSION, 0, 7), (0, 9, 0)]:
        with pytest.raises(P.ProtocolError, match=r"hash type [379], which this host does not "
                                                  r"know \(1 crc32, 2 sha256\)") as e:
            F.BootStatus.unpack(_status_reply(flags, aht, sht))
        assert e.value.code == P.E_ARG
    st = F.BootStatus.unpack(_status_reply(F.F_ACTIVE | F.F_SESSION, F.HASH_SHA256, F.HASH_CRC32))
    assert st.active_hash == bytes(range(32)) and st.session_hash == bytes(range(64, 68))
    none = F.BootStatus.unpack(_status_reply(0, 0, 0))  # no image, no upload: no hash
    assert not none.has_active and none.active_hash == b"" and none.session_hash == b""


def test_upload_lost_at_a_reset_is_reported() -> None:
    """A device whose read of the upload in progress failed at its last reset reported no
    upload at all, and `fixel flash` said "fresh upload" as if nothing had been lost; IMAGE_STATUS
    flag 0x10 now says so, and so does the summary."""
    st = F.BootStatus.unpack(_status_reply(F.F_ACTIVE | F.F_SESSION_LOST, F.HASH_CRC32, 0))
    assert st.session_lost and st.has_active and not st.has_session and not st.fault
    res = F.FlashResult(100, 0, 100, 1, st)
    text = F.summary(res, "sha256")
    assert text.startswith("flashed 100 bytes (fresh upload)")
    assert "could not read its upload in progress at its last reset" in text
    clean = F.BootStatus.unpack(_status_reply(F.F_ACTIVE, F.HASH_CRC32, 0))
    assert not clean.session_lost
    assert "could not read" not in F.summary(F.FlashResult(100, 0, 100, 1, clean), "sha256")
