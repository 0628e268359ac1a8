"""``fishmj render``: an off-screen (EGL) MP4 or GIF of one mission into renders/."""

from __future__ import annotations

import sys
import time

from fishmj.cli.common import add_command, emit
from fishmj.cli.run import (
    add_task_arguments,
    add_video_arguments,
    mission_from_args,
    print_table,
    run_task,
    video_options,
)
from fishmj.resources import RENDERS
from fishmj.video import check_video_path


def add_parser(sub) -> None:
    p = add_command(sub, "render", "off-screen MP4 or GIF of a mission (legend, readout)", run)
    add_task_arguments(p)
    p.add_argument(
        "--out", default=None, help="MP4 or GIF path (default renders/<domain>_<task>.mp4)"
    )
    add_video_arguments(p)
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    out = str(
        check_video_path("--out", args.out or str(RENDERS / (args.task.replace("/", "_") + ".mp4")))
    )
    mission = mission_from_args(args)
    t0 = time.perf_counter()
    result = run_task(mission, args.seed, 1, video=out, options=video_options(args))
    result["video"] = out
    result["wall_s"] = time.perf_counter() - t0
    print(f"wrote {out} in {result['wall_s']:.1f} s", file=sys.stderr)
    return emit(result, args.json, print_table)
