"""``fishmj formation``: a follower's cost of transport over its slot behind a leader."""

from __future__ import annotations

import sys

from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.paths import check_output_dir

PLANTS = ("mujoco", "mujoco-exact")  # the plants with the wake knob


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "formation",
        "formation-energy study: a follower's cost of transport "
        "over (d_f, phi_f) (and tail phase) behind a leader, relative to swimming "
        "alone; table, heatmap PNG, JSON",
        run,
    )
    p.add_argument("--quick", action="store_true", help="3 x 3 slots, 16 s runs")
    p.add_argument(
        "--no-wake",
        action="store_true",
        help="wake off: nothing couples the fish (every ratio is 1)",
    )
    p.add_argument(
        "--tail-hz",
        type=float,
        default=0.0,
        help="flapping tail frequency (Hz); > 0 adds the tail phase difference axis",
    )
    p.add_argument("--plant", default="mujoco", help=f"one of {', '.join(PLANTS)}")
    p.add_argument(
        "--pick",
        default=None,
        metavar="SPEC",
        help="then let this follower controller spec (e.g. nmpc, pddpg, los) fly the best "
        "slot and measure its saving against the same run without the wake",
    )
    p.add_argument("--out", default="runs/formation", help="folder for formation.png")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def _table(result: dict) -> str:
    tail = result["tail_hz"] > 0
    lines = [
        f"{'d_f m':>6} {'phi_f deg':>9}"
        + (f" {'phase deg':>9}" if tail else "")
        + f" {'CoT J/m':>8} {'ratio':>7} {'slot err m':>10}"
    ]
    for c in result["cells"]:
        lines.append(
            f"{c['d_f']:6.2f} {c['phi_f_deg']:9.1f}"
            + (f" {c['tail_phase_deg']:9.1f}" if tail else "")
            + f" {c['follower_cot_j_per_m']:8.3f} {c['follower_cot_ratio']:7.3f}"
            f" {c['slot_error_m']:10.3f}"
        )
    return "\n".join(lines)


def finding(result: dict) -> str:
    """Where the follower saves most, in words."""
    b = result["best"]
    phase = f", tail phase {b['tail_phase_deg']:g} deg" if result["tail_hz"] > 0 else ""
    saving = 100 * (1 - b["follower_cot_ratio"])
    return (
        f"the follower saves most at d_f = {b['d_f']:g} m, phi_f = {b['phi_f_deg']:g} deg"
        f"{phase}: cost of transport x {b['follower_cot_ratio']:.3f} of swimming alone "
        f"({saving:+.1f}% saved; alone {result['alone_cot_j_per_m']:.2f} J/m at "
        f"{result['speed_m_s']:.3f} m/s)"
    )


def run(args) -> int:
    if args.plant not in PLANTS:
        raise InputError(f"--plant {args.plant!r}: expected one of {', '.join(PLANTS)}")
    from fishmj.controllers import parse_spec
    from fishmj.studies import formation

    if args.pick is not None:
        args.pick = str(parse_spec(args.pick, "--pick"))

    out = check_output_dir("--out", args.out)
    setup = formation.FormationSetup.default(args.quick, not args.no_wake, args.tail_hz, args.plant)
    result = formation.run(setup)
    figure = formation.save_heatmap(result, out / "formation.png")
    result |= {"figure": str(figure), "finding": finding(result)}
    stream = sys.stderr if args.json else sys.stdout
    print(_table(result), file=stream)
    print(result["finding"], file=stream)
    if args.pick is not None:
        picked = result["picked"] = formation.pick_slot(setup, result, args.pick)
        print(
            f"{args.pick} flying that slot: {picked['cot_wake_j_per_m']:.3f} J/m with the "
            f"wake, {picked['cot_no_wake_j_per_m']:.3f} without (x {picked['cot_ratio']:.3f}, "
            f"mean slot error {picked['slot_error_m']:.2f} m)",
            file=stream,
        )
    print(f"heatmap: {figure}", file=stream)
    if args.json:
        print_json(result)
    return 0
