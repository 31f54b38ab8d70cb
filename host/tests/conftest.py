"""Shared pytest fixtures for the host tool and the end-to-end tests."""
from __future__ import annotations

import os
import shutil
import tty
from pathlib import Path
from typing import Iterator, Tuple

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("FIXEL_BUILD", REPO / "build"))


def require(condition: bool, reason: str) -> None:
    """Skip when a tool is missing, or fail under FIXEL_REQUIRE_ALL=1 (CI)."""
    if condition:
        return
    if os.environ.get("FIXEL_REQUIRE_ALL") == "1":
        pytest.fail(f"required but missing: {reason}")
    pytest.skip(reason)


def require_tool(name: str) -> str:
    path = shutil.which(name)
    require(path is not None, f"{name} not found on PATH")
    assert path is not None
    return path


@pytest.fixture
def repo() -> Path:
    return REPO


@pytest.fixture
def pty_pair() -> Iterator[Tuple[int, str]]:
    """A raw pty: the master's descriptor and the slave's path (nobody reads the master
    unless the test does)."""
    master, slave = os.openpty()
    tty.setraw(slave)
    path = os.ttyname(slave)
    os.close(slave)
    yield master, path
    os.close(master)
