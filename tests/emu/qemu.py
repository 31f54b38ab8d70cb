"""Starting QEMU Cortex-M boards for tests and benchmarks, always bounded and always reaped.

run_semihosted() runs a program to its semihosting exit. Board() starts a firmware with its
UART on a TCP socket (QEMU waits for the client before starting the CPU) and a QMP socket
for screendumps and memory reads; use it as a context manager so QEMU is killed on exit.
"""
from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any, Optional

QEMU = os.environ.get("QEMU_ARM", "qemu-system-arm")


class QemuMissing(RuntimeError):
    pass


def qemu_path() -> str:
    path = shutil.which(QEMU)
    if path is None:
        raise QemuMissing(f"{QEMU} not found on PATH")
    return path


def _base_args(elf: str, machine: str, cpu: Optional[str], icount: bool) -> list[str]:
    args = [qemu_path(), "-M", machine, "-display", "none", "-monitor", "none",
            "-nodefaults", "-net", "none", "-kernel", str(elf)]
    if cpu:
        args += ["-cpu", cpu]
    if icount:
        args += ["-icount", "shift=0,align=off,sleep=off"]
    return args


def run_semihosted(elf: str, machine: str = "lm3s6965evb", cpu: Optional[str] = None,
                   timeout: float = 120.0, icount: bool = False) -> tuple[int, str]:
    """Runs to the program's exit; returns (status, stdout). Status 124 on timeout."""
    args = _base_args(elf, machine, cpu, icount)
    args += ["-serial", "none", "-semihosting-config", "enable=on,target=native"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
        out = "".join(l + "\n" for l in out.splitlines() if "Timer with period zero" not in l)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        return 124, out or ""
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Board:
    """A QEMU board running firmware with UART0 on tcp://127.0.0.1:port and a QMP socket.

    The CPU starts once the first client connects to the UART port (wait=on)."""

    def __init__(self, elf: str, machine: str = "lm3s6965evb", cpu: Optional[str] = None,
                 icount: bool = False, semihosting: bool = False) -> None:
        self.elf = str(elf)
        self.machine, self.cpu, self.icount, self.semihosting = machine, cpu, icount, semihosting
        self.port = free_port()
        self.tmp = tempfile.TemporaryDirectory(prefix="fixel-qemu-")
        self.qmp_path = str(Path(self.tmp.name) / "qmp.sock")
        self.proc: Optional[subprocess.Popen[bytes]] = None
        self._qmp: Optional[socket.socket] = None
        self._qmp_buf = b""

    @property
    def url(self) -> str:
        return f"socket://127.0.0.1:{self.port}"

    def start(self) -> "Board":
        args = _base_args(self.elf, self.machine, self.cpu, self.icount)
        args += ["-serial", f"tcp:127.0.0.1:{self.port},server=on,wait=on,nodelay=on",
                 "-qmp", f"unix:{self.qmp_path},server=on,wait=off"]
        if self.semihosting:
            args += ["-semihosting-config", "enable=on,target=native"]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        deadline = time.monotonic() + 10
        connected = False
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                err = self.proc.stderr.read().decode(errors="replace") if self.proc.stderr else ""
                raise RuntimeError(f"QEMU exited with {self.proc.returncode}: {err}")
            if not connected:
                # QEMU may create its QMP socket only after the UART's first client came
                # (wait=on). This probe is that client; QEMU then accepts the real one.
                try:
                    with socket.create_connection(("127.0.0.1", self.port), timeout=0.2):
                        connected = True
                except OSError:
                    time.sleep(0.05)
                    continue
            if Path(self.qmp_path).exists():
                return self
            time.sleep(0.05)
        raise RuntimeError("QEMU did not open its sockets within 10 s")

    def qmp(self, command: str, **arguments: Any) -> Any:
        if self._qmp is None:
            self._qmp = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            self._qmp.settimeout(10)
            self._qmp.connect(self.qmp_path)
            self._qmp_read()                         # greeting
            self._qmp_send({"execute": "qmp_capabilities"})
            self._qmp_read()
        msg: dict[str, Any] = {"execute": command}
        if arguments:
            msg["arguments"] = arguments
        self._qmp_send(msg)
        reply = self._qmp_read()
        if "error" in reply:
            raise RuntimeError(f"QMP {command}: {reply['error']}")
        return reply.get("return")

    def _qmp_send(self, msg: dict[str, Any]) -> None:
        assert self._qmp is not None
        self._qmp.sendall(json.dumps(msg).encode() + b"\r\n")

    def _qmp_read(self) -> dict[str, Any]:
        assert self._qmp is not None
        while True:
            while b"\n" not in self._qmp_buf:
                chunk = self._qmp.recv(65536)
                if not chunk:
                    raise RuntimeError("QMP connection closed")
                self._qmp_buf += chunk
            line, self._qmp_buf = self._qmp_buf.split(b"\n", 1)
            if not line.strip():
                continue
            msg = json.loads(line)
            if "event" in msg:
                continue
            return msg

    def screendump(self, path: str) -> None:
        self.qmp("screendump", filename=str(path))

    def memsave(self, addr: int, size: int) -> bytes:
        out = Path(self.tmp.name) / f"mem-{addr:x}.bin"
        self.qmp("pmemsave", val=addr, size=size, filename=str(out))
        return out.read_bytes()

    def stop(self) -> None:
        if self._qmp is not None:
            self._qmp.close()
            self._qmp = None
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait(timeout=10)
            if self.proc.stderr:
                self.proc.stderr.close()
            self.proc = None
        self.tmp.cleanup()

    def __enter__(self) -> "Board":
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc: object) -> None:
        self.stop()


def read_ppm(path: str) -> tuple[int, int, bytes]:
    """(width, height, RGB bytes) of a binary P6 PPM with maxval 255."""
    data = Path(path).read_bytes()
    fields: list[bytes] = []
    pos = 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    pos += 1
    if fields[0] != b"P6" or fields[3] != b"255":
        raise ValueError(f"{path}: not a P6 PPM with maxval 255")
    w, h = int(fields[1]), int(fields[2])
    return w, h, data[pos:pos + w * h * 3]
