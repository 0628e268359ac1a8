"""``fishmj protocol``: the paper's training protocol seed by seed from ``fishmj train`` logs,
Done onsets beside the paper's convergence episodes (:mod:`fishmj.studies.protocol`)."""

from __future__ import annotations

from pathlib import Path

from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "protocol",
        "the paper's training protocol per seed: Done onsets of fishmj train logs beside the "
        "paper's convergence episodes, Fig. 3 over the seeds",
        run,
    )
    p.add_argument("logs", nargs="+", type=Path, help="fishmj train log.csv files (one N_p)")
    p.add_argument("--out", type=Path, default=None, help="write fig3.png here")
    p.add_argument("--smooth", type=int, default=10, help="moving-average window of the curves")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    from fishmj.studies import protocol

    if args.smooth < 1:
        raise InputError(f"--smooth {args.smooth}: expected >= 1")
    result = protocol.protocol(args.logs, args.out, args.smooth)
    print(protocol.markdown(result))
    if result["figures"]:
        print("figures: " + ", ".join(result["figures"]))
    if args.json:
        print_json(result)
    return 0
