"""``fishmj cards``: the model cards' **Checks** bullets in ``policies/README.md``, rendered from
the JSON that their check commands wrote (:mod:`fishmj.reproduce.cards`); ``--run`` reruns
those commands first, one at a time, and rewrites their JSON."""

from __future__ import annotations

import io
import json
import os
import shlex
import sys
import time
from collections.abc import Sequence
from contextlib import redirect_stdout
from pathlib import Path

from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.files import atomic_write_text
from fishmj.jsonio import dumps
from fishmj.paths import check_output_dir
from fishmj.reproduce import cards
from fishmj.studies.options import parse_list


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "cards",
        "the model cards' recorded checks in policies/README.md, from the JSON their check "
        "commands wrote; --run reruns the checks first",
        run,
    )
    p.add_argument(
        "--run",
        default=None,
        metavar="NAME,...",
        help=f"rerun these checks first (or all): {', '.join(cards.CHECKS)}",
    )
    p.add_argument("--checks", default="policies/checks", help="folder of the checks' JSON")
    p.add_argument("--readme", default="policies/README.md", help="the model cards to rewrite")
    p.add_argument(
        "--results",
        default="docs/results.json",
        help="fishmj reproduce's metrics (the N_p sweep's card)",
    )
    p.add_argument("--json", action="store_true", help="last stdout line: the checks rerun")


def run_check(argv: Sequence[str]) -> dict:
    """``fishmj ARGV --json`` run here: its JSON, after the command line, the machine, the load
    average at the start and the seconds it took (its other stdout goes to stderr)."""
    from fishmj.cli import main
    from fishmj.machine import describe

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    out = io.StringIO()
    t0 = time.perf_counter()
    with redirect_stdout(out):
        code = main([*argv, "--json"])
    wall_s = time.perf_counter() - t0
    command = "fishmj " + shlex.join(argv)
    *lines, last = out.getvalue().splitlines() or [""]
    if code != 0:
        raise InputError(f"`{command}` exited with status {code}")
    if lines:
        print("\n".join(lines), file=sys.stderr)
    head = {"command": command, "machine": describe(), "load": load, "wall_s": wall_s}
    return head | json.loads(last)


def run(args) -> int:
    names = [] if args.run is None else parse_list("--run", args.run, [*cards.CHECKS, "all"])
    names = list(cards.CHECKS) if "all" in names else names
    folder = check_output_dir("--checks", args.checks)
    ran = {}
    for name in names:
        print(f"cards: {cards.command(name)}", file=sys.stderr)
        ran[name] = run_check(cards.CHECKS[name])
        atomic_write_text(folder / f"{name}.json", dumps(ran[name], indent=1) + "\n")
    try:
        checks = cards.load_checks(folder)
    except (OSError, json.JSONDecodeError) as e:
        raise InputError(
            f"--checks {args.checks}: {e} (`fishmj cards --run all` writes them)"
        ) from e
    try:
        results = json.loads(Path(args.results).read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise InputError(f"--results {args.results}: {e}") from e
    readme = Path(args.readme)
    try:
        text = cards.render(readme.read_text(), checks, results)
    except InputError as e:  # a recorded JSON that its command did not write
        raise InputError(f"--checks {args.checks} / --results {args.results}: {e}") from None
    except (OSError, ValueError) as e:
        raise InputError(f"--readme {args.readme}: {e}") from e
    atomic_write_text(readme, text)
    print(f"cards: {readme} ({len(cards.CARDS)} cards)", file=sys.stderr)
    if args.json:
        print_json(ran)
    return 0
