"""``fishmj render``: an off-screen (EGL) MP4 of one mission into renders/."""

from __future__ import annotations

import sys
import time

from fishmj.cli.common import add_command, emit
from fishmj.cli.run import add_task_arguments, mission_from_args, print_table, run_task
from fishmj.resources import RENDERS
from fishmj.validation import check_video_file


def add_parser(sub) -> None:
    p = add_command(sub, "render", "off-screen MP4 of a mission (top view, trails, clock)", run)
    add_task_arguments(p)
    p.add_argument("--out", default=None, help="MP4 path (default renders/<domain>_<task>.mp4)")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    out = str(
        check_video_file("--out", args.out or str(RENDERS / (args.task.replace("/", "_") + ".mp4")))
    )
    mission = mission_from_args(args)
    t0 = time.perf_counter()
    result = run_task(mission, args.seed, 1, video=out)
    result["video"] = out
    result["wall_s"] = time.perf_counter() - t0
    print(f"wrote {out} in {result['wall_s']:.1f} s", file=sys.stderr)
    return emit(result, args.json, print_table)
