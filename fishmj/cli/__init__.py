"""The ``fishmj`` command: one sub-command per module in this package.

Each command module defines ``add_parser(subparsers)`` returning its parser with
``func=run`` set. User errors (``InputError``) exit with status 2 and one stderr line.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from fishmj.errors import InputError

# Sub-command modules, in help order.
COMMANDS = ["simulate"]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fishmj",
        description="Robotic-fish target following and schooling: models, tasks, controllers, studies.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"fishmj.cli.{name}").add_parser(sub)
    return parser




def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"fishmj {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
