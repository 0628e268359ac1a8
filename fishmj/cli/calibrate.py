"""``fishmj calibrate``: re-fit the realistic plant's fluid to Table 1 and store the result."""

from __future__ import annotations

from fishmj.cli.common import add_command, print_json
from fishmj.mjcf import CALIBRATION_JSON
from fishmj.params import PARAM_NAMES, TABLE1


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "calibrate",
        "fit the mujoco plant's fluid (sizes, density, viscosity, fluidcoef) so that "
        "sysid finds Table 1; about a minute",
        run,
    )
    p.add_argument("--out", default=str(CALIBRATION_JSON), help="where to store the calibration")
    p.add_argument("--seed", type=int, default=0, help="excitation seed (as fishmj sysid)")
    p.add_argument("--max-evals", type=int, default=200, help="plant identifications at most")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    from fishmj.calibrate import calibrate, save
    from fishmj.errors import InputError
    from fishmj.paths import check_output_file
    from fishmj.validation import check_seed

    if args.max_evals < 1:
        raise InputError(f"--max-evals={args.max_evals}: expected an integer >= 1")
    out = check_output_file("--out", args.out)
    cal, ident = calibrate(seed=check_seed("--seed", args.seed), max_evals=args.max_evals)
    record = save(cal, ident, args.seed, out)
    if args.json:
        print_json(record)
        return 0
    for k, v in cal.as_dict().items():
        print(f"{k:11} {v}")
    rel = record["rel_err"]
    for k in PARAM_NAMES:
        ref = getattr(TABLE1, k)
        print(f"{k:6} {getattr(ident, k):9.4f} (Table 1 {ref}, {100 * rel[k]:+.2f}%)")
    print(f"stored in {args.out}")
    return 0
