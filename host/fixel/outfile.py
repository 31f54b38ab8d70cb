"""Output files written whole or not at all: the bytes go to a new file beside the target,
which is then renamed over it. A write that fails part way (a full disk, an I/O error) leaves
an older file as it was and no partial one."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Union


def replace_with(path: Union[str, Path], data: bytes) -> None:
    """Writes data to path through a temporary file in the same directory (a rename within one
    file system is atomic). A symlink at path is followed, as open() would follow it."""
    target = Path(path).resolve()
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()
