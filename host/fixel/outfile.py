"""Output files written whole or not at all: the bytes go to a new file beside the target,
which is then renamed over it. A write that fails part way (a full disk, an I/O error) leaves
an older file as it was and no partial one.

A target that exists and is not a regular file (a terminal, a pipe, /dev/null, /dev/stdout)
is written in place: there is no older file to keep, and a rename would replace the device
node itself (as root, in /dev) or fail. So is a path to an open descriptor (/dev/stdout,
/dev/fd/N, /proc/self/fd/N) that leads to a regular file, as after `>> log`: the name stands
for the descriptor, and a rename would replace the whole log instead of appending to it.

A file replaced keeps its permission bits (rwx for user, group and others; set-id bits are
dropped, as a write by anyone but root would clear them). A symlink is followed to its target,
also a dangling one: the target is created and the link kept (as sim/outfile.c does). A link
whose target does not fit in PATH_MAX (4096 bytes with its NUL), the last name's or a
directory's along the path, is refused, "File name too long", as the kernel and fixel-sim refuse
it: os.readlink would return it cut there, another file's path.

Every failure is an OutputError naming the file asked for (not the temporary beside it):
"cannot write fw.uf2: No space left on device"."""
from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path
from typing import IO, List, Optional, Tuple, Union


class OutputError(OSError):
    """A write to an output file failed; str() names the file and the reason."""

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"


def named(path: Union[str, Path], e: OSError) -> OutputError:
    """e as an OutputError about path (an OutputError already is one)."""
    if isinstance(e, OutputError):
        return e
    return OutputError(e.errno, e.strerror or str(e), str(path))


def _existing(path: Union[str, Path]) -> Optional[os.stat_result]:
    """The status of path followed through symlinks, or None when nothing is there."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        return None


# Linux's PATH_MAX: a symlink's target and its NUL fit in it; os.readlink reads this many bytes
# at most and returns a longer target (on a file system that keeps one) cut, with no error
_PATH_MAX = 4096


# a process's open descriptors, as /dev/stdout, /dev/fd/N and /proc/self/fd/N lead to them
_FD_DIR = re.compile(r"/proc/([0-9]+)(?:/task/[0-9]+)?/fd")


def _check_links(path: Union[str, Path]) -> Optional[Tuple[int, int]]:
    """Raises ENAMETOOLONG when a symlink that Path.resolve() would follow has a target
    os.readlink cannot return whole: a directory's part way along path as well as the last
    name's and those it leads to, since resolve() follows a cut directory link to another
    directory. The walk is os.path.realpath's, name by name; the kernel refuses such a link
    itself, so a plain open() never follows one. A walk that reaches an open descriptor's
    link (/dev/stdout's /proc/PID/fd/1) stops there and returns (PID, descriptor)."""
    base = os.getcwd() if not os.path.isabs(path) else "/"
    pending = _parts(os.fspath(path))
    hops = 0
    while pending and hops <= 40:  # a link loop is os.stat's ELOOP, in _existing
        name = pending.pop(0)
        if name == "..":
            base = os.path.dirname(base)
            continue
        cur = os.path.join(base, name)
        try:
            if not stat.S_ISLNK(os.lstat(cur).st_mode):
                base = cur
                continue
        except OSError:  # nothing there, or not reachable: the open reports it
            return None
        fd_dir = _FD_DIR.fullmatch(base)
        if fd_dir is not None and name.isdigit():
            return int(fd_dir.group(1)), int(name)
        target = os.readlink(cur)
        if len(os.fsencode(target)) >= _PATH_MAX:
            raise OSError(errno.ENAMETOOLONG, os.strerror(errno.ENAMETOOLONG), str(path))
        hops += 1
        if os.path.isabs(target):
            base = "/"
        pending = _parts(target) + pending
    return None


def _parts(path: str) -> List[str]:
    """The names along path, without the empty and "." ones."""
    return [n for n in path.split("/") if n not in ("", ".")]


class Replacing:
    """A file opened for writing that takes the place of path only at commit(). discard()
    (or a failed commit) removes the new file and leaves path as it was. A symlink at path is
    followed, as open() would follow it."""

    def __init__(self, path: Union[str, Path]) -> None:
        self.tmp: Optional[Path] = None
        self.name = str(path)
        try:
            self._open(path)
        except OSError as e:
            raise named(path, e) from None

    def _open(self, path: Union[str, Path]) -> None:
        st = _existing(path)
        if st is not None and not stat.S_ISREG(st.st_mode):
            self.target = Path(path)
            self.file: IO[bytes] = open(path, "wb")
            return
        descriptor = _check_links(path)
        if descriptor is not None:
            self._open_descriptor(path, *descriptor)
            return
        self.target = Path(path).resolve()
        for k in range(100):
            tmp = self.target.with_name(f".{self.target.name}.{os.getpid()}.{k}.tmp")
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                continue
            self.tmp = tmp
            self.file = os.fdopen(fd, "wb")
            if st is not None:
                try:
                    os.fchmod(fd, stat.S_IMODE(st.st_mode) & 0o777)
                except OSError:  # a file system without modes (FAT): the bytes still go
                    pass
            return
        raise OutputError(errno.EEXIST, "cannot create a temporary file beside it", str(path))

    def _open_descriptor(self, path: Union[str, Path], pid: int, fd: int) -> None:
        """A path to an open descriptor (/dev/stdout redirected to a file) names the
        descriptor, not the file: written in place. One of this process's is written
        through a copy of it, so `>> log` appends and `1<>file` keeps its offset, as a
        write to the descriptor itself would."""
        self.target = Path(path)
        if pid == os.getpid():
            self.file = os.fdopen(os.dup(fd), "wb")
        else:
            self.file = open(path, "wb")

    def write(self, data: bytes) -> None:
        try:
            self.file.write(data)
        except OSError as e:
            raise named(self.name, e) from None

    def commit(self) -> None:
        """Flushes the bytes to the disk and renames the new file over the target."""
        try:
            self.file.flush()
            if self.tmp is not None:
                os.fsync(self.file.fileno())
            self.file.close()
            if self.tmp is not None:
                os.replace(self.tmp, self.target)
                self.tmp = None
        except OSError as e:
            raise named(self.name, e) from None
        finally:
            self.discard()

    def discard(self) -> None:
        """Closes the new file and removes it; the target is left as it was."""
        if not self.file.closed:
            try:
                self.file.close()
            except OSError:  # the bytes it could not flush are dropped with the file
                pass
        if self.tmp is not None:
            try:
                self.tmp.unlink()
            except FileNotFoundError:
                pass
            self.tmp = None


def replace_with(path: Union[str, Path], data: bytes) -> None:
    """Writes data to path through a temporary file in the same directory (a rename within one
    file system is atomic)."""
    out = Replacing(path)
    try:
        out.write(data)
    except BaseException:
        out.discard()
        raise
    out.commit()
