"""USB DFU 1.1 download against a simulated device behind a fake pyusb backend."""
from __future__ import annotations

import random
from pathlib import Path
from typing import List, Optional, Tuple

import pytest

from fakeusb import DFU_ERROR, DFU_IDLE, ERR_VERIFY, DfuModel, FakeBackend, FakeDevice, dfu_backend
from fixel import dfu
from fixel.errors import EXIT_IO, EXIT_NO_DEVICE, EXIT_VERIFY, LinkTimeout, NoDeviceError
from fixel.usbutil import find_device


def _img(n: int, seed: int = 5) -> bytes:
    return random.Random(seed).randbytes(n)


def test_parse_functional_descriptor() -> None:
    extra = bytes([9, 0x21, 0x0B, 0xE8, 0x03, 0x00, 0x08, 0x1A, 0x01])
    f = dfu.parse_functional(extra)
    assert f == dfu.Functional(0x0B, 1000, 2048, 0x011A)
    assert dfu.parse_functional(b"") is None


@pytest.mark.parametrize("size", [1, 63, 64, 65, 1000])
def test_download_exact_image(size: int) -> None:
    model = DfuModel(transfer_size=64, poll_ms=3)
    image = _img(size)
    blocks = dfu.flash(0x0483, 0xDF11, image, backend=dfu_backend(model))
    assert bytes(model.memory) == image  # the device received exactly the image
    assert blocks == (size + 63) // 64
    assert model.manifested == 1 and model.state == DFU_IDLE
    assert model.early_polls == 0  # the host slept bwPollTimeout in dfuDNBUSY
    # each block: DNLOAD then GETSTATUS polls; the end is a zero-length DNLOAD
    assert model.log.count("DNLOAD") == blocks + 1
    assert "UPLOAD" in model.log  # read back for verification


def test_host_that_ignores_poll_timeout_would_fail() -> None:
    """The model is strict: polling during dfuDNBUSY without sleeping is caught."""
    model = DfuModel(transfer_size=64, poll_ms=500)  # long: an instant re-poll is always early
    with pytest.raises(dfu.DfuError, match="errSTALLEDPKT"):
        dfu.flash(0x0483, 0xDF11, _img(200), backend=dfu_backend(model), sleep=lambda s: None)
    assert model.early_polls >= 1
    assert model.state == DFU_IDLE  # cleared after the failure


def test_error_state_is_cleared_and_reported() -> None:
    model = DfuModel(transfer_size=64, poll_ms=2, fail_block=3)
    with pytest.raises(dfu.DfuError, match=r"errWRITE after block 3 .*CLRSTATUS") as ei:
        dfu.flash(0x0483, 0xDF11, _img(640), backend=dfu_backend(model))
    assert ei.value.exit_code == EXIT_IO
    assert "CLRSTATUS" in model.log and model.state == DFU_IDLE
    assert len(model.memory) == 3 * 64  # nothing after the failed block was sent
    assert model.log[-1] == "CLRSTATUS"


def test_verify_status_maps_to_exit_5() -> None:
    model = DfuModel(transfer_size=64, poll_ms=1, fail_block=0, fail_status=ERR_VERIFY)
    with pytest.raises(dfu.DfuVerifyError) as ei:
        dfu.flash(0x0483, 0xDF11, _img(100), backend=dfu_backend(model))
    assert ei.value.exit_code == EXIT_VERIFY


def test_read_back_mismatch_fails_verification() -> None:
    model = DfuModel(transfer_size=64, poll_ms=1, corrupt_upload=True)
    with pytest.raises(dfu.DfuVerifyError, match="read back differs .* byte 0"):
        dfu.flash(0x0483, 0xDF11, _img(100), backend=dfu_backend(model))


def test_leftover_error_state_cleared_first() -> None:
    model = DfuModel(transfer_size=32, poll_ms=1)
    model.state, model.status = DFU_ERROR, 3
    image = _img(100)
    dfu.flash(0x0483, 0xDF11, image, backend=dfu_backend(model))
    assert model.log[:2] == ["GETSTATUS", "CLRSTATUS"]
    assert bytes(model.memory) == image


def test_not_manifestation_tolerant() -> None:
    model = DfuModel(transfer_size=64, poll_ms=1, attributes=0x01)
    image = _img(300)
    dfu.flash(0x0483, 0xDF11, image, backend=dfu_backend(model))
    assert bytes(model.memory) == image and model.manifested == 1
    assert "UPLOAD" not in model.log


@pytest.mark.parametrize("tolerant", [True, False], ids=["tolerant", "not-tolerant"])
def test_manifestation_failure_is_reported(tolerant: bool) -> None:
    """A device that is not manifestation tolerant and ended manifestation in dfuERROR
    (errFIRMWARE: the image it received is unusable) was taken for one that reset and
    vanished, as such devices may: the download was reported as a success."""
    model = DfuModel(transfer_size=64, poll_ms=1, attributes=0x07 if tolerant else 0x01,
                     manifest_fail_status=10)
    with pytest.raises(dfu.DfuError, match="errFIRMWARE during manifestation") as ei:
        dfu.flash(0x0483, 0xDF11, _img(300), backend=dfu_backend(model))
    assert ei.value.exit_code == EXIT_IO
    assert model.state == DFU_IDLE and model.log[-1] == "CLRSTATUS"


def test_no_device() -> None:
    with pytest.raises(NoDeviceError, match="no USB device 1234:5678") as ei:
        dfu.flash(0x1234, 0x5678, b"x", backend=FakeBackend([DfuModel()]))
    assert ei.value.exit_code == EXIT_NO_DEVICE


def test_device_without_dfu_interface() -> None:
    model = DfuModel()
    model.interfaces[0].bInterfaceClass = 0xFF
    with pytest.raises(NoDeviceError, match="no DFU interface"):
        dfu.flash(0x0483, 0xDF11, b"x", backend=dfu_backend(model))


class NoWinUsbBackend(FakeBackend):
    """libusb on Windows for a device without the WinUSB driver: LIBUSB_ERROR_NOT_SUPPORTED,
    which pyusb raises as NotImplementedError, when opening the device (claim=False) or, on a
    composite device, when claiming its interface (claim=True)."""

    def __init__(self, devices: List[DfuModel], claim: bool) -> None:
        super().__init__(list(devices))
        self.claim = claim

    def open_device(self, dev: FakeDevice) -> FakeDevice:
        if not self.claim:
            raise NotImplementedError("Operation not supported or unimplemented on this platform")
        return dev

    def claim_interface(self, dev_handle: FakeDevice, intf: int) -> None:
        raise NotImplementedError("Operation not supported or unimplemented on this platform")


@pytest.mark.parametrize("claim", [False, True])
def test_device_libusb_cannot_use_names_the_driver(claim: bool) -> None:
    """libusb without WinUSB (NotImplementedError from pyusb) was reported as "cannot configure
    the USB device: Operation not supported", or, failing at the interface, as a DFU request
    failure (exit code 4); neither said which driver to install."""
    with pytest.raises(NoDeviceError) as ei:
        dfu.flash(0x0483, 0xDF11, _img(100), backend=NoWinUsbBackend([DfuModel()], claim))
    assert "WinUSB" in str(ei.value) and "Zadig" in str(ei.value)
    assert ei.value.exit_code == EXIT_NO_DEVICE


def test_backend_falls_back_to_libusb_package(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without a system libusb, the backend comes from libusb-package."""
    import libusb_package
    import usb.backend.libusb1

    from fixel import usbutil

    monkeypatch.setattr(usb.backend.libusb1, "get_backend", lambda *a, **k: None)
    sentinel = object()
    monkeypatch.setattr(libusb_package, "get_libusb1_backend", lambda: sentinel)
    assert usbutil.default_backend() is sentinel
    monkeypatch.setattr(libusb_package, "get_libusb1_backend", lambda: None)
    with pytest.raises(NoDeviceError, match="no libusb backend found"):
        usbutil.find_device(1, 2)


def test_real_backend_loads() -> None:
    from fixel import usbutil

    assert usbutil.default_backend() is not None


@pytest.mark.parametrize("code,words", [(13, "udev rule"), (16, "resource busy"), (19, "went away")])
def test_usb_errors_explained(code: int, words: str) -> None:
    import usb.core

    from fixel.usbutil import explain

    assert words in explain(usb.core.USBError("x", errno=code))


def test_unplugged_usb_device_gives_the_cause_once() -> None:
    """libusb's LIBUSB_ERROR_NO_DEVICE text already says "it may have been disconnected"."""
    import usb.core

    from fixel.usbutil import explain

    err = usb.core.USBError("No such device (it may have been disconnected)", -4, 19)
    assert explain(err) == "[Errno 19] No such device: the device went away (unplugged or reset)"


def test_runtime_device_is_detached_first() -> None:
    """A device running its application: DETACH, USB reset, then the download in DFU mode."""
    model = DfuModel(transfer_size=64, poll_ms=1, runtime=True)
    image = _img(300)
    dfu.flash(0x0483, 0xDF11, image, backend=dfu_backend(model))
    assert model.log.index("DETACH") < model.log.index("RESET") < model.log.index("DNLOAD")
    assert bytes(model.memory) == image


def test_device_that_does_not_come_back() -> None:
    model = DfuModel(runtime=True)
    model.usb_reset = lambda: None  # type: ignore[method-assign]  # stays in the application
    with pytest.raises(NoDeviceError, match="did not come back in DFU mode"):
        dfu.detach(0x0483, 0xDF11, dfu.DfuDevice.open(
            find_device(0x0483, 0xDF11, dfu_backend(model))), dfu_backend(model), wait_s=0.3)
    assert "DNLOAD" not in model.log


def test_to_idle_refuses_application_mode() -> None:
    model = DfuModel()
    model.state = 0  # appIDLE reported by a DFU-mode interface: something is wrong
    d = dfu.DfuDevice.open(find_device(0x0483, 0xDF11, dfu_backend(model)))
    with pytest.raises(dfu.DfuError, match="appIDLE"):
        d.to_idle()


def test_get_state_and_abort() -> None:
    model = DfuModel(transfer_size=64, poll_ms=1)
    d = dfu.DfuDevice.open(find_device(0x0483, 0xDF11, dfu_backend(model)))
    assert d.get_state() == DFU_IDLE
    d.dnload(0, b"x" * 10)
    d.wait((5,), "after block 0", 2.0)  # dfuDNLOAD-IDLE
    assert d.get_state() == 5
    d.abort()  # an unfinished download is abandoned, back to dfuIDLE
    assert d.get_state() == DFU_IDLE and model.manifested == 0


@pytest.mark.parametrize("data", [
    b":10000000000102030405060708090A0B0C0D0E0F78\n:00000001FF\n",
    b"\x7fELF\x01\x01\x01" + bytes(57),
    None,  # a UF2 file
], ids=["hex", "elf", "uf2"])
@pytest.mark.parametrize("how", [["--dfu", "0483:df11"], ["--port", "socket://127.0.0.1:9"]])
def test_cli_refuses_an_image_that_is_not_raw(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                              data: Optional[bytes], how: List[str]) -> None:
    """A HEX, ELF or UF2 file given to `fixel flash --dfu` or `--port` was flashed byte for
    byte, its text or headers as the firmware."""
    from fixel import flash, uf2
    from fixel.cli import main

    sent: List[bytes] = []

    def dfu_flash(vid: int, pid: int, image: bytes, **kw: object) -> int:
        sent.append(image)
        return 1

    def cli_flash(args: object, image: bytes) -> int:
        sent.append(image)
        return 0

    monkeypatch.setattr(dfu, "flash", dfu_flash)
    monkeypatch.setattr(flash, "cli_flash", cli_flash)
    fw = tmp_path / "fw.img"
    fw.write_bytes(data if data is not None else uf2.encode(_img(300), 0x2000, None))
    assert main(["-q", "flash", *how, str(fw)]) == 2
    assert sent == []


class _Scripted(dfu.DfuDevice):
    """Answers GETSTATUS from a list of (state, bwPollTimeout ms), the last one repeated."""

    def __init__(self, answers: List[Tuple[int, int]]) -> None:
        super().__init__(dev=None)
        self.answers = answers
        self.polls = 0

    def get_status(self) -> dfu.Status:
        state, poll_ms = self.answers[min(self.polls, len(self.answers) - 1)]
        self.polls += 1
        return dfu.Status(0, poll_ms, state, 0)


class _Clock:
    """Stands in for the time module in fixel.dfu: sleeping advances monotonic() at once."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.now = 0.0
        self.slept: List[float] = []
        monkeypatch.setattr(dfu, "time", self)

    def monotonic(self) -> float:
        return self.now

    def sleep(self, s: float) -> None:
        self.slept.append(s)
        self.now += s


def test_huge_poll_timeout_is_cut_to_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    """A device reporting bwPollTimeout 0xFFFFFF ms in dfuDNBUSY made the host sleep 4.6 hours
    before it looked at its deadline: the sleep is now bounded by the time left."""
    clock = _Clock(monkeypatch)
    d = _Scripted([(dfu.DNBUSY, 0xFFFFFF)])
    with pytest.raises(LinkTimeout, match=r"stayed in dfuDNBUSY after block 0 for 10 s"):
        d.wait((dfu.DNLOAD_IDLE,), "after block 0", 10.0, clock.sleep)
    assert max(clock.slept) <= 10.0 and clock.now <= 10.0
    assert d.polls == 2  # polled again at the deadline before failing


def test_device_done_by_the_deadline_despite_a_huge_poll_timeout(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock(monkeypatch)
    d = _Scripted([(dfu.DNBUSY, 0xFFFFFF), (dfu.DNLOAD_IDLE, 0)])
    st = d.wait((dfu.DNLOAD_IDLE,), "after block 0", 10.0, clock.sleep)
    assert st.state == dfu.DNLOAD_IDLE and clock.slept == [10.0]


def test_slow_erase_polls_again_within_the_deadline(monkeypatch: pytest.MonkeyPatch) -> None:
    """Several waits of bwPollTimeout each, all within the deadline, are slept in full."""
    clock = _Clock(monkeypatch)
    d = _Scripted([(dfu.DNBUSY, 3000)] * 3 + [(dfu.DNLOAD_IDLE, 0)])
    st = d.wait((dfu.DNLOAD_IDLE,), "after block 0", 10.0, clock.sleep)
    assert st.state == dfu.DNLOAD_IDLE and clock.slept == [3.0, 3.0, 3.0]
