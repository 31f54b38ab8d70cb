"""The simulator as a board: starts `fixel-sim serve --pty` and talks to it over the pty.

    sim://                         default panel of the simulator
    sim://?width=160&height=120&format=rgb565&rate=92160&rxbuf=4096&record=/tmp/s.fxs

Query keys are passed to `fixel-sim serve` as --KEY VALUE (see `fixel-sim serve --help`).
The binary is $FIXEL_SIM, else build/o2/fixel-sim of this repository.
"""
from __future__ import annotations

import os
import subprocess

from pathlib import Path
from typing import Dict, List, Optional
from urllib.parse import parse_qsl, urlsplit

from ..errors import NoDeviceError
from . import Transport, register
from .serial import SerialTransport

REPO = Path(__file__).resolve().parents[3]


def sim_binary() -> Path:
    env = os.environ.get("FIXEL_SIM")
    if env:
        return Path(env)
    return REPO / "build" / "o2" / "fixel-sim"


def parse_sim_url(url: str) -> Dict[str, str]:
    parts = urlsplit(url)
    return {k: v for k, v in parse_qsl(parts.query)}


class SimProcess:
    """A running `fixel-sim serve --pty`; .path is the pty's slave."""

    def __init__(self, options: Optional[Dict[str, str]] = None, binary: Optional[Path] = None) -> None:
        exe = binary or sim_binary()
        if not exe.exists():
            raise NoDeviceError(f"simulator not built: {exe} (run `make build/o2/fixel-sim`)")
        args: List[str] = [str(exe), "serve", "--pty"]
        for key, value in (options or {}).items():
            args += [f"--{key.replace('_', '-')}", value]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline().strip()
        if not line.startswith("/"):
            err = self.proc.stderr.read() if self.proc.stderr else ""
            self.proc.kill()
            self.proc.wait()
            raise NoDeviceError(f"fixel-sim serve did not start: {line} {err}".strip())
        self.path = line

    def alive(self) -> bool:
        return self.proc.poll() is None

    def signal(self, sig: int) -> None:
        self.proc.send_signal(sig)

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=3)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream is not None:
                stream.close()


class SimTransport(Transport):
    """A serial transport over the pty of a simulator it started and stops on close."""

    def __init__(self, url: str = "sim://") -> None:
        self.sim = SimProcess(parse_sim_url(url))
        try:
            self._serial = SerialTransport(self.sim.path, exclusive=False)
        except Exception:
            self.sim.stop()
            raise
        self.url = url

    def read(self, n: int, timeout: float) -> bytes:
        return self._serial.read(n, timeout)

    def write(self, data: bytes) -> None:
        self._serial.write(data)

    def close(self) -> None:
        self._serial.close()
        self.sim.stop()


def _open(url: str) -> Transport:
    return SimTransport(url)


register("sim", _open)

__all__ = ["SimProcess", "SimTransport", "sim_binary", "parse_sim_url"]

