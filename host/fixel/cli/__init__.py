"""The `fixel` command line: a thin layer over fixel.api, fixel.mesh, fixel.scene, fixel.uf2
and fixel.dfu.

Commands live in a table. To add one, write a function in one of COMMAND_MODULES (or a new
module listed there) and register it:

    def _ping_args(p: argparse.ArgumentParser) -> None:
        p.add_argument("--count", type=int, default=10)

    @command("ping", help="time round trips to the board", args=_ping_args, device=True)
    def cmd_ping(args: argparse.Namespace) -> int:
        with connect(args) as dev:      # fixel.cli.device.connect: --port, FIXEL_PORT, VID:PID
            ...
        return 0

device=True adds --port and --timeout. Each command gets the parsed arguments and returns an
exit code; it raises fixel.errors exceptions for failures, which main() maps to exit codes once:
0 ok, 2 usage (and invalid input files), 3 no device, 4 I/O error or timeout, 5 verification.
"""
from __future__ import annotations

import argparse
import importlib
import math
import sys
from dataclasses import dataclass
from typing import Callable, Dict, List, NoReturn, Optional, Sequence

from fixel import errors

ArgsFn = Callable[[argparse.ArgumentParser], None]
RunFn = Callable[[argparse.Namespace], int]


@dataclass
class Command:
    name: str
    help: str
    run: RunFn
    args: Optional[ArgsFn] = None
    device: bool = False  # takes --port and connects to a board
    description: str = ""


COMMANDS: Dict[str, Command] = {}
#: Modules whose @command functions make up the CLI, in --help order.
COMMAND_MODULES: List[str] = ["fixel.cli.files", "fixel.cli.device", "fixel.cli.flashing",
                              "fixel.cli.anim"]


def command(name: str, help: str, args: Optional[ArgsFn] = None, device: bool = False,
            description: str = "") -> Callable[[RunFn], RunFn]:
    """Register a command function in the table."""
    def deco(fn: RunFn) -> RunFn:
        COMMANDS[name] = Command(name, help, fn, args, device, description or (fn.__doc__ or help))
        return fn
    return deco


def number(finite: bool = False, minimum: Optional[float] = None) -> Callable[[str], float]:
    """argparse type: a float that is not NaN (nor infinite, with finite), >= minimum if given.
    float() alone takes 'nan', which every comparison of the stream loop reads as false."""
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid number: {text!r}") from None
        if math.isnan(v) or (finite and math.isinf(v)):
            raise argparse.ArgumentTypeError(f"{text}: give a finite number")
        if minimum is not None and v < minimum:
            raise argparse.ArgumentTypeError(f"{text}: must be >= {minimum:g}")
        return v
    return parse


def count(text: str) -> int:
    """argparse type: a whole number >= 0."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid count: {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text}: must be >= 0")
    return v


def add_device_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("device")
    g.add_argument("-p", "--port", metavar="URL",
                   help="device: a serial port (PATH?baud=N, default 115200), socket://HOST:PORT, sim://, "
                        "hid://VID:PID, usb://VID:PID (default: $FIXEL_PORT, else detected by USB VID:PID)")
    g.add_argument("--timeout", type=number(finite=True, minimum=0.0), default=2.0, metavar="S",
                   help="seconds to wait for the device to answer HELLO when connecting "
                        "(default 2, at least 0.5); later answers are waited for by the "
                        "link's retransmissions, not by this")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(errors.EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    for m in COMMAND_MODULES:
        importlib.import_module(m)
    parser = _Parser(
        prog="fixel",
        description="Fixel host tool: stream meshes and scenes to a board or the simulator, "
                    "capture frames, convert meshes, flash firmware.",
        epilog="exit codes: 0 ok, 2 usage or invalid input, 3 no device, 4 I/O error or "
               "timeout, 5 verification failed. 'fixel COMMAND --help' for each command.")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars or notes")
    parser.add_argument("-v", "--verbose", action="store_true", help="tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for c in COMMANDS.values():
        p = sub.add_parser(c.name, help=c.help, description=c.description)
        # -q and -v also work after the command name
        p.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                       help=argparse.SUPPRESS)
        p.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                       help=argparse.SUPPRESS)
        if c.args:
            c.args(p)
        if c.device:
            add_device_options(p)
        p.set_defaults(_run=c.run)
    return parser


def note(args: argparse.Namespace, text: str) -> None:
    """Information for the user on stderr (stdout stays for results)."""
    if not getattr(args, "quiet", False):
        print(text, file=sys.stderr, flush=True)


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # --help (0) or a usage error (2)
        return int(e.code or 0) if not isinstance(e.code, str) else errors.EXIT_USAGE
    if not getattr(args, "_run", None):
        parser.print_help(sys.stderr)
        return errors.EXIT_USAGE
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print("fixel: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return errors.EXIT_IO
    except Exception as exc:  # every failure leaves through one exit-code map
        if args.verbose:
            import traceback

            traceback.print_exc()
        print(f"fixel: error: {describe(exc)}", file=sys.stderr)
        return exit_code(exc)


def exit_code(exc: BaseException) -> int:
    """fixel.errors classes carry their code; the protocol's own errors map here."""
    if isinstance(exc, errors.FixelError):
        return exc.exit_code
    try:
        from fixel.protocol import ProtocolError

        if isinstance(exc, ProtocolError):
            return errors.EXIT_IO
    except ImportError:  # pragma: no cover
        pass
    return errors.exit_code_for(exc)


def describe(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return text if isinstance(exc, (errors.FixelError, OSError)) else f"{type(exc).__name__}: {text}"


def run() -> None:  # console entry point alternative
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
