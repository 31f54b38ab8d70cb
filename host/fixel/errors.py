"""Errors of the host tool, each mapped once to the CLI's exit code.

Exit codes (also in host/README.md):
    0  ok
    2  usage: a bad argument, or an input file (mesh, scene, image) that fails validation,
       on the host or on the device (fixel.flash.BootError for the image)
    3  no device: nothing found to connect to, or the transport's library is missing
    4  I/O error or timeout on the link
    5  verification failed: the device or a file did not hold what was written
"""
from __future__ import annotations

EXIT_OK = 0
EXIT_USAGE = 2
EXIT_NO_DEVICE = 3
EXIT_IO = 4
EXIT_VERIFY = 5


class FixelError(Exception):
    """Base of every error the host tool reports to its user."""

    exit_code: int = EXIT_IO


class UsageError(FixelError):
    """A bad argument or option."""

    exit_code = EXIT_USAGE


class InputError(UsageError):
    """An input file (mesh, scene, texture) that cannot be used; says which file and why."""


class NoDeviceError(FixelError):
    """No device found, or the library a transport needs is missing."""

    exit_code = EXIT_NO_DEVICE


class LinkIOError(FixelError):
    """An I/O error or a timeout on the link."""

    exit_code = EXIT_IO


class LinkTimeout(LinkIOError):
    """The device did not answer in time."""


class VerifyError(FixelError):
    """What was read back or reported does not match what was written."""

    exit_code = EXIT_VERIFY


def exit_code_for(exc: BaseException) -> int:
    """Exit code for any exception: FixelError subclasses carry their own, OS errors are I/O."""
    if isinstance(exc, FixelError):
        return exc.exit_code
    if isinstance(exc, (OSError, TimeoutError)):
        return EXIT_IO
    return EXIT_IO
