"""Picking: which object, triangle and point a device shows at a pixel (PICK, 0x54).

The device casts the ray through the pixel centre from the inverse of its view-projection
(firmware/include/fixel/pick.h) and answers with the nearest hit of what it draws.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Any, Optional, Tuple

from fixel import protocol as P
from fixel.errors import UsageError, VerifyError
from fixel.link import DeviceError

PICK = 0x54
PICK_REPLY = PICK | 0x80
REPLY = struct.Struct("<hHIiiiiiiii")   # 40 bytes
NO_SPHERE = 1


@dataclass(frozen=True)
class PickHit:
    object_id: Optional[int]            # None: nothing under the pixel
    triangle: int = 0
    barycentric: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    t: float = 0.0                      # world units from the near plane along the ray
    depth: float = 0.0                  # eye-space depth
    point: Tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def hit(self) -> bool:
        return self.object_id is not None

    def describe(self, x: int, y: int) -> str:
        if not self.hit:
            return f"({x}, {y}): nothing"
        b = ", ".join(f"{v:.4f}" for v in self.barycentric)
        p = ", ".join(f"{v:.4f}" for v in self.point)
        return (f"({x}, {y}): object {self.object_id}, triangle {self.triangle}, "
                f"barycentric ({b}), depth {self.depth:.4f}, point ({p})")


def pack_request(x: int, y: int, flags: int = 0) -> bytes:
    if not (0 <= x <= 0xFFFF and 0 <= y <= 0xFFFF):
        raise UsageError(f"pixel ({x}, {y}) out of range")
    return struct.pack("<HHI", x, y, flags)


def unpack_reply(payload: bytes) -> PickHit:
    if len(payload) != REPLY.size:
        # the device's answer, not the caller's argument: as fixel.api's replies that do not decode
        raise VerifyError(f"PICK reply of {len(payload)} bytes, expected {REPLY.size}")
    obj, _, tri, b0, b1, b2, t, depth, px, py, pz = REPLY.unpack(payload)
    if obj < 0:
        return PickHit(None)
    s = 1.0 / 65536.0
    return PickHit(obj, tri, (b0 * s, b1 * s, b2 * s), t * s, depth * s, (px * s, py * s, pz * s))


def pick(dev: Any, x: int, y: int, *, no_sphere: bool = False) -> PickHit:
    """PICK at pixel (x, y) of the device's current scene (fixel.api.Device)."""
    w, h = getattr(dev, "width", None), getattr(dev, "height", None)
    if w is not None and h is not None and not (0 <= x < w and 0 <= y < h):
        raise UsageError(f"pixel ({x}, {y}) is outside the {w}x{h} panel")
    try:
        frame = dev._query(PICK, pack_request(x, y, NO_SPHERE if no_sphere else 0))
    except DeviceError as e:
        if e.code != P.E_TYPE:
            raise
        # firmware from before PICK: no HELLO_INFO feature bit tells, so its E_TYPE does; a
        # usage error (exit 2), as fixel fault on a device without the record
        raise UsageError("this device does not know PICK (0x54): its firmware has no picking") from None
    return unpack_reply(bytes(frame.payload))
