"""Bad mesh files given to device commands: a clear error, an exit code, and the device is
never opened, so nothing can be sent half-way."""
from __future__ import annotations

import json
import socket
import threading
from pathlib import Path
from typing import Dict, Iterator, List, Tuple

import pytest

from fixel.cli import main
from meshgen import TETRA_V, stl_bytes, write_big_obj, write_ply_ascii


class Listener:
    """A TCP port standing in for a board: records every connection and byte it gets."""

    def __init__(self) -> None:
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(1)
        self.srv.settimeout(0.1)
        self.url = "socket://127.0.0.1:%d" % self.srv.getsockname()[1]
        self.connections = 0
        self.received: List[bytes] = []
        self._stop = False
        self.t = threading.Thread(target=self._run, daemon=True)
        self.t.start()

    def _run(self) -> None:
        while not self._stop:
            try:
                c, _ = self.srv.accept()
            except OSError:
                continue
            self.connections += 1
            c.settimeout(0.2)
            while not self._stop:
                try:
                    d = c.recv(4096)
                except socket.timeout:
                    continue
                except OSError:
                    break
                if not d:
                    break
                self.received.append(d)
            c.close()

    def close(self) -> None:
        self._stop = True
        self.t.join(2)
        self.srv.close()


@pytest.fixture
def board() -> Iterator[Listener]:
    b = Listener()
    yield b
    b.close()


def _bad_files(tmp: Path) -> Dict[str, Tuple[Path, str]]:
    files = {}
    p = tmp / "nan.obj"
    p.write_text("v 0 0 0\nv 0 nan 0\nv 0 1 0\nf 1 2 3\n")
    files["nan"] = (p, "non-finite coordinate")
    p = tmp / "oor.ply"
    write_ply_ascii(p, TETRA_V, [(0, 1, 2), (0, 1, 7)])
    files["index"] = (p, "vertex")
    p = tmp / "empty.obj"
    p.write_text("")
    files["empty"] = (p, "empty")
    p = tmp / "cut.stl"
    p.write_bytes(stl_bytes([((0, 0, 0), (1, 0, 0), (0, 1, 0))] * 4)[:-7])
    files["truncated"] = (p, "truncated")
    files["100k"] = (write_big_obj(tmp / "big.obj", 100_000), "100000 vertices")
    return files


@pytest.mark.parametrize("case", ["nan", "index", "empty", "truncated", "100k"])
def test_stream_refuses_before_connecting(tmp_path: Path, board: Listener, case: str,
                                          capsys: pytest.CaptureFixture) -> None:
    path, message = _bad_files(tmp_path)[case]
    rc = main(["stream", str(path), "--spin", "--frames", "1", "--port", board.url])
    err = capsys.readouterr().err
    assert rc == 2
    assert f"fixel: error: {path}" in err and message in err
    assert board.connections == 0 and board.received == []


@pytest.mark.parametrize("case", ["nan", "index", "empty", "truncated", "100k"])
def test_render_refuses_before_connecting(tmp_path: Path, board: Listener, case: str,
                                          capsys: pytest.CaptureFixture) -> None:
    path, message = _bad_files(tmp_path)[case]
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({
        "meshes": {"good": {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [0, 1, 2]},
                   "bad": {"file": path.name}},
        "objects": [{"mesh": "good"}, {"mesh": "bad"}]}))
    rc = main(["render", str(scene), "-o", str(tmp_path / "out.png"), "--port", board.url])
    err = capsys.readouterr().err
    assert rc == 2
    assert "meshes.bad: mesh file" in err and message in err
    assert board.connections == 0 and board.received == []
    assert not (tmp_path / "out.png").exists()


def test_bad_output_name_refused_before_connecting(tmp_path: Path, board: Listener) -> None:
    scene = Path(__file__).parent / "data" / "scene_basic.json"
    assert main(["render", str(scene), "-o", str(tmp_path / "out.jpg"), "--port", board.url]) == 2
    assert board.connections == 0


def test_silent_port_times_out_with_exit_4(tmp_path: Path, board: Listener,
                                           capsys: pytest.CaptureFixture) -> None:
    """A port where nothing answers HELLO: exit code 4, after bytes were only HELLOs."""
    assert main(["info", "--port", board.url, "--timeout", "0.5"]) == 4
    assert "no HELLO answer" in capsys.readouterr().err
