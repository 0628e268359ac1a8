"""The ``fishmj`` command: one sub-command per module in this package.

Every module here that defines ``add_parser(subparsers)`` is a sub-command; it adds its parser
with ``func`` set (see ``common.add_command``). User errors (``InputError``) exit with status 2
and one stderr line.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from fishmj.errors import InputError


def _command_modules() -> list:
    mods = [
        importlib.import_module(f"{__name__}.{m.name}")
        for m in pkgutil.iter_modules(__path__)
        if not m.name.startswith("_")
    ]
    return [m for m in mods if hasattr(m, "add_parser")]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fishmj",
        description="Robotic-fish target following and schooling: models, tasks, controllers.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in _command_modules():
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"fishmj {args.command}: error: {exc}", file=sys.stderr)
        return 2
