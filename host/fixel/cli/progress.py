"""Progress bars for long transfers (tqdm), silent under --quiet or when stderr is no terminal
unless forced."""
from __future__ import annotations

import sys
from typing import Callable, Optional


class Progress:
    def __init__(self, total: int, desc: str, enabled: bool = True, unit: str = "B") -> None:
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=desc, unit=unit, unit_scale=True,
                            unit_divisor=1024, file=sys.stderr, leave=True,
                            disable=None if not _forced() else False)

    def update(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def callback(self) -> Callable[[int], None]:
        return self.update


def _forced() -> bool:
    import os

    return os.environ.get("FIXEL_PROGRESS") == "1"


def progress(args: object, total: int, desc: str) -> Progress:
    return Progress(total, desc, enabled=not getattr(args, "quiet", False))


def maybe(cb: Optional[Callable[[int], None]]) -> Callable[[int], None]:
    return cb if cb is not None else (lambda n: None)
