"""Port choice: --port, then FIXEL_PORT, then auto-detection by VID:PID."""
from __future__ import annotations

import pytest

from fixel import ports
from fixel.errors import NoDeviceError, UsageError

P = ports.PortInfo
FIXEL = P("/dev/ttyACM0", 0x1209, 0x0001, "Fixel")
CP = P("/dev/ttyUSB0", 0x10C4, 0xEA60, "CP2102")
CH = P("/dev/ttyUSB1", 0x1A86, 0x7523, "CH340")
OTHER = P("/dev/ttyS0", None, None, "ttyS0")


def test_order_of_choice() -> None:
    assert ports.choose("socket://x:1", {"FIXEL_PORT": "/dev/a"}, [FIXEL]) == "socket://x:1"
    assert ports.choose(None, {"FIXEL_PORT": "/dev/a"}, [FIXEL]) == "/dev/a"
    assert ports.choose(None, {}, [OTHER, CP, FIXEL]) == "/dev/ttyACM0"
    assert ports.choose(None, {}, [OTHER, CP]) == "/dev/ttyUSB0"


def test_ambiguous_and_missing() -> None:
    with pytest.raises(UsageError, match="several serial bridges"):
        ports.choose(None, {}, [CP, CH])
    with pytest.raises(UsageError, match="several Fixel boards"):
        ports.choose(None, {}, [FIXEL, P("/dev/ttyACM1", 0x1209, 0x0001)])
    with pytest.raises(NoDeviceError, match=r"no Fixel device found .*/dev/ttyS0") as ei:
        ports.choose(None, {}, [OTHER])
    assert ei.value.exit_code == 3


def test_extra_ids_from_env() -> None:
    board = P("/dev/ttyACM3", 0xCAFE, 0x4001)
    assert ports.choose(None, {"FIXEL_USB_IDS": "cafe:4001"}, [CP, board]) == "/dev/ttyACM3"
    with pytest.raises(UsageError, match="FIXEL_USB_IDS"):
        ports.fixel_ids({"FIXEL_USB_IDS": "nonsense"})


def test_list_ports_runs() -> None:
    assert all(isinstance(p, ports.PortInfo) for p in ports.list_ports())


def test_hid_boards_listed(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    import hid

    from fixel.cli import main

    monkeypatch.setattr(hid, "enumerate", lambda vid=0, pid=0: [
        {"serial_number": "F1", "product_string": "Fixel HID"}] if (vid, pid) == (0x1209, 1) else [])
    assert ports.list_hid() == [("hid://1209:0001?serial=F1", "Fixel Fixel HID")]
    # a serial number with URL syntax in it comes back whole from the listed URL
    from fixel.transport.hid import parse_url

    for serial in ("A+B", "x&y=1", "50%", "s#1", "a b/c?"):
        monkeypatch.setattr(hid, "enumerate", lambda vid=0, pid=0, s=serial: [
            {"serial_number": s, "product_string": "Fixel HID"}] if (vid, pid) == (0x1209, 1) else [])
        ((url, _),) = ports.list_hid()
        assert parse_url(url)["serial"] == serial, url
    monkeypatch.setattr(hid, "enumerate", lambda vid=0, pid=0: [
        {"serial_number": "F1", "product_string": "Fixel HID"}] if (vid, pid) == (0x1209, 1) else [])
    monkeypatch.setattr(ports, "list_ports", lambda: [CP])
    assert main(["ports"]) == 0
    out = capsys.readouterr().out
    assert "* /dev/ttyUSB0" in out and "10c4:ea60" in out and "CP210x" in out
    assert "hid://1209:0001?serial=F1" in out
