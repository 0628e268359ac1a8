"""``fishmj train``: PDDPG training (Algorithm 1) with a progress bar, logs and checkpoints."""

from __future__ import annotations

import argparse
import dataclasses
import json
import typing
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

import torch

from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.tasks import TASKS
from fishmj.plants import PLANTS
from fishmj.validation import check_output_dir, check_seed, parse_key_values, read_text

# Option strings of a field other than its --field-name (the first shows first in --help).
OPTION_NAMES = {
    "seeds": ["--seed", "--seeds"],
    "nps": ["--np", "--nps"],
    "exploration_noise": ["--noise", "--exploration-noise"],
    "task_kwargs": ["--task-arg"],
}


def add_parser(sub) -> None:
    p = add_command(sub, "train", "train PDDPG (Algorithm 1); logs and checkpoints into --out", run)
    defaults = TrainConfig()
    hints = typing.get_type_hints(TrainConfig)
    for f in dataclasses.fields(TrainConfig):
        flags = OPTION_NAMES.get(f.name, [f"--{f.name.replace('_', '-')}"])
        p.add_argument(
            *flags,
            dest=f.name,
            help=f.metadata["help"],
            **_kind(hints[f.name], getattr(defaults, f.name)),
        )
    p.add_argument("--out", default="runs/train", help="output folder")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue from OUT/checkpoint.pt with the settings of OUT/config.json; with "
        "--episodes N above the run's, continue it to N episodes (resumes are exact, so this is "
        "the run of N episodes)",
    )
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="last stdout line: the run summary as JSON")


def _kind(tp: Any, default: Any) -> dict[str, Any]:
    """argparse keywords of a TrainConfig field of type ``tp``: its parser and its default as
    the command line writes it."""
    if tp is bool:
        return {"action": argparse.BooleanOptionalAction, "default": default}
    if get_origin(tp) is Literal:
        return {"choices": list(get_args(tp)), "default": default}
    if tp is dict:  # task_kwargs: KEY=VALUE items, checked against the task's arguments
        return {"action": "append", "metavar": "KEY=VALUE", "default": []}
    if get_origin(tp) in (list, tuple):
        args = get_args(tp)
        length = len(args) if get_origin(tp) is tuple else None
        shown = ",".join(map(str, default))
        return {"type": _comma_list(args[0], length), "metavar": "V,V,...", "default": shown}
    return {"type": tp, "default": default}


def _comma_list(item: type, length: int | None):
    """A comma-list converter (its name shows in argparse's one-line error)."""

    def parse(text: str) -> list:
        values = [item(v) for v in text.split(",")]  # ValueError -> argparse's one-line error
        if length is not None and len(values) != length:
            raise ValueError(text)
        return values

    parse.__name__ = f"comma-separated list of {f'{length} ' if length else ''}{item.__name__}"
    return parse


def config_from_args(args) -> TrainConfig:
    """The TrainConfig an argument namespace asks for."""
    if args.plant not in PLANTS:
        raise InputError(f"--plant {args.plant!r}: expected one of {', '.join(PLANTS)}")
    if args.task not in TASKS:
        raise InputError(f"--task {args.task!r}: expected one of {', '.join(TASKS)}")
    kw = {f.name: getattr(args, f.name) for f in dataclasses.fields(TrainConfig)}
    names = [f.name for f in dataclasses.fields(TASKS[args.task])]
    kw["task_kwargs"] = parse_key_values("--task-arg", args.task_kwargs or [], names)
    for s in kw["seeds"]:
        check_seed("--seed", s)
    return TrainConfig(**kw)


def resumed_config(path: Path) -> TrainConfig:
    """The TrainConfig stored in ``path`` (a run's config.json), or InputError naming
    --resume and the file when it is missing, not a JSON object, or a field is of the wrong
    type or out of range."""
    try:
        data = json.loads(read_text("--resume", path))
    except json.JSONDecodeError as exc:
        raise InputError(
            f"--resume: {path} is damaged (not JSON: {exc.msg}, line {exc.lineno})"
        ) from None
    if not isinstance(data, dict):
        raise InputError(
            f"--resume: {path} is damaged (a JSON {type(data).__name__}; expected "
            "an object of TrainConfig fields)"
        )
    defaults = TrainConfig()
    for key, value in data.items():
        default = getattr(defaults, key, value)
        if not _same_kind(value, default):
            kind = "a number" if default is None else type(default).__name__
            raise InputError(f"--resume: {path} is damaged ({key}={value!r}: expected {kind})")
    try:
        return TrainConfig.from_dict(data)
    except (InputError, TypeError) as exc:
        raise InputError(f"--resume: {path} is damaged ({exc})") from None


def _same_kind(value, default) -> bool:
    """Whether a JSON value can stand for a TrainConfig default (numbers for numbers, lists
    for lists and tuples, None only where None is the default)."""
    if default is None:
        return value is None or (isinstance(value, int | float) and not isinstance(value, bool))
    if isinstance(default, bool | str | dict):
        return type(value) is type(default)
    if isinstance(default, int | float):
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, list) and all(_same_kind(v, d) for v, d in zip(value, default))


def extended(cfg: TrainConfig, episodes: int) -> TrainConfig:
    """``cfg`` continued to ``episodes`` (a resumed run can only grow: its policy is exported
    when the last episode ends)."""
    if episodes < cfg.episodes:
        raise InputError(
            f"--episodes {episodes} with --resume: the run has {cfg.episodes} episodes; "
            "a resumed run can only be extended"
        )
    return dataclasses.replace(cfg, episodes=episodes)


def run(args) -> int:
    from fishmj.pddpg.trainer import Trainer

    if args.threads < 1:
        raise InputError(f"--threads {args.threads}: expected >= 1")
    torch.set_num_threads(args.threads)
    out = check_output_dir("--out", args.out)
    if args.resume:
        cfg = resumed_config(out / "config.json")
        if args.episodes != TrainConfig().episodes:
            cfg = extended(cfg, args.episodes)
        try:
            trainer = Trainer(cfg, out, resume=True)
        except InputError as exc:  # a missing, empty or damaged checkpoint (names the file)
            raise InputError(f"--resume: {exc}") from None
        except (KeyError, RuntimeError, ValueError) as exc:  # tensors of another config
            first = str(exc).strip().splitlines()[0]
            raise InputError(
                f"--resume: {out / 'checkpoint.pt'} is damaged or does not match "
                f"{out / 'config.json'} ({first})"
            ) from None
    else:
        trainer = Trainer(config_from_args(args), out)
    status = trainer.run(progress=not args.no_progress)
    summary = {"status": status, **trainer.summary()}
    if args.json:
        print_json(summary)
    else:
        for s in summary["slots"]:
            print(
                f"seed {s['seed']} N_p {s['np']}: {s['episodes']} episodes, "
                f"final return {s['final_return']}, final Done rate {s['final_done_rate']}"
            )
        print(
            f"{status}: {summary['env_steps']} steps in {summary['train_seconds']} s "
            f"({summary['seed_updates_per_s']} seed-updates/s), out {out}"
        )
    return 0 if status == "finished" else 130
