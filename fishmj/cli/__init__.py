"""The ``fishmj`` command: one sub-command per module in this package.

Every module here that defines ``add_parser(subparsers)`` is a sub-command named after the
module, ``_`` written ``-`` (``follower_table.py`` is ``fishmj follower-table``); it adds its
parser with ``func`` set (see ``common.add_command``). Only the module of the command being run
is imported (``fishmj --help`` imports them all), so a command pays for the libraries it uses
and no others. User errors (``InputError``, and argparse's own) exit with
status 2 and one stderr line; an operating-system error (a full disk) with 1 and one line;
Ctrl-C and SIGTERM with 130 and one line (no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import signal
import sys

from fishmj.arguments import join_negative_values
from fishmj.errors import InputError


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one stderr line (no usage block), exit status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def command_names() -> list[str]:
    """Names of the sub-commands (their modules' names, ``_`` written ``-``)."""
    return [
        m.name.replace("_", "-")
        for m in pkgutil.iter_modules(__path__)
        if not m.name.startswith("_") and m.name != "common"
    ]


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser with every sub-command, or only ``only`` when it names one."""
    parser = Parser(
        prog="fishmj",
        description="Robotic-fish target following and schooling: models, tasks, controllers.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    names = [only] if only in command_names() else command_names()
    for name in names:
        importlib.import_module(f"{__name__}.{name.replace('-', '_')}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        argv = join_negative_values(sys.argv[1:] if argv is None else argv)
        args = build_parser(argv[0] if argv else None).parse_args(argv)
    except SystemExit as exc:  # --help (0) or an argparse error (2, its line already printed)
        return int(exc.code or 0)
    except KeyboardInterrupt:  # while the command's modules load: nothing has run
        print("fishmj: interrupted before the command started", file=sys.stderr)
        return 130
    previous = signal.signal(signal.SIGTERM, _interrupt)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"fishmj {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the machine, not the input: a full disk, a vanished folder
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"fishmj {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            f"fishmj {args.command}: interrupted; what finished is kept (the same command "
            "continues a study, --resume a training run)",
            file=sys.stderr,
        )
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupt(signum: int, frame) -> None:
    """SIGTERM as Ctrl-C: ``finally`` blocks stop workers and close files on the way out."""
    raise KeyboardInterrupt
