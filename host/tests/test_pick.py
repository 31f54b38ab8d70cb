"""fixel.pick: the PICK request and reply codec, and pick() over a fake device."""
from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import List, Tuple

import pytest

from fixel import pick as fp
from fixel.errors import UsageError, VerifyError


@dataclass
class _Frame:
    payload: bytes


class _FakeDevice:
    width, height = 64, 48

    def __init__(self, reply: bytes) -> None:
        self.reply = reply
        self.sent: List[Tuple[int, bytes]] = []

    def _query(self, typ: int, payload: bytes) -> _Frame:
        self.sent.append((typ, payload))
        return _Frame(self.reply)


def _reply(obj: int, tri: int = 0) -> bytes:
    def q(v: float) -> int:
        return int(round(v * 65536))
    return struct.pack("<hHIiiiiiiii", obj, 0, tri, q(0.25), q(0.25), q(0.5), q(3.0), q(2.5),
                       q(1.0), q(-2.0), q(0.5))


def test_hit_and_miss() -> None:
    dev = _FakeDevice(_reply(3, 17))
    hit = fp.pick(dev, 10, 20)
    assert dev.sent == [(fp.PICK, struct.pack("<HHI", 10, 20, 0))]
    assert hit.object_id == 3 and hit.triangle == 17
    assert hit.barycentric == (0.25, 0.25, 0.5) and hit.depth == 2.5 and hit.point == (1.0, -2.0, 0.5)
    assert "object 3, triangle 17" in hit.describe(10, 20)
    fp.pick(dev, 1, 2, no_sphere=True)
    assert dev.sent[-1][1] == struct.pack("<HHI", 1, 2, 1)
    miss = fp.pick(_FakeDevice(_reply(-1)), 0, 0)
    assert miss.object_id is None and not miss.hit and "nothing" in miss.describe(0, 0)


def test_bad_input() -> None:
    with pytest.raises(UsageError, match="outside the 64x48 panel"):
        fp.pick(_FakeDevice(_reply(0)), 64, 0)


def test_reply_of_the_wrong_size() -> None:
    """A PICK reply of 39 or 41 bytes was a plain ValueError (exit 4, 'ValueError: PICK reply
    of 39 bytes'); the other replies that do not decode are VerifyErrors (exit 5)."""
    for reply in (_reply(0)[:39], _reply(0) + b"\0"):
        with pytest.raises(VerifyError, match=f"{len(reply)} bytes"):
            fp.pick(_FakeDevice(reply), 1, 1)
